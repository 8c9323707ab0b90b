//! Independent host-side f64 versions of the formulas (reference-semantics.md 2.1, 2.3),
//! written from the text, not from the tensor code, to check values the goldens only pin.

/// A row-major NCHW image on the host.
#[derive(Debug, Clone)]
pub struct Image {
    pub shape: [usize; 4],
    pub data: Vec<f64>,
}

impl Image {
    pub fn new(shape: [usize; 4], data: &[f32]) -> Self {
        assert_eq!(shape.iter().product::<usize>(), data.len());
        Image { shape, data: data.iter().map(|v| *v as f64).collect() }
    }

    pub fn at(&self, b: usize, c: usize, h: usize, w: usize) -> f64 {
        let [_, cs, hs, ws] = self.shape;
        self.data[((b * cs + c) * hs + h) * ws + w]
    }
}

/// Reflection about the edge pixel (index -1 -> 1, n -> n-2).
fn reflect(i: isize, n: usize) -> usize {
    if i < 0 {
        (-i) as usize
    } else if i as usize >= n {
        2 * n - 2 - i as usize
    } else {
        i as usize
    }
}

/// The five 3x3 reflection-padded window means `[mx, my, E[x^2], E[y^2], E[xy]]` per pixel.
fn ssim_moments(x: &Image, y: &Image) -> Vec<[f64; 5]> {
    let [bs, cs, hs, ws] = x.shape;
    let mut out = Vec::with_capacity(x.data.len());
    for b in 0..bs {
        for c in 0..cs {
            for h in 0..hs {
                for w in 0..ws {
                    let mut m = [0.0f64; 5];
                    for dy in -1isize..=1 {
                        for dx in -1isize..=1 {
                            let (hh, ww) =
                                (reflect(h as isize + dy, hs), reflect(w as isize + dx, ws));
                            let (a, e) = (x.at(b, c, hh, ww), y.at(b, c, hh, ww));
                            for (slot, v) in m.iter_mut().zip([a, e, a * a, e * e, a * e]) {
                                *slot += v / 9.0;
                            }
                        }
                    }
                    out.push(m);
                }
            }
        }
    }
    out
}

const SSIM_C1: f64 = 0.0001;
const SSIM_C2: f64 = 0.0009;

/// monodepth2's SSIM loss map, f64.
pub fn ssim_loss(x: &Image, y: &Image) -> Vec<f64> {
    ssim_moments(x, y)
        .into_iter()
        .map(|[mx, my, xx, yy, xy]| {
            let (sx, sy, sxy) = (xx - mx * mx, yy - my * my, xy - mx * my);
            let n = (2.0 * mx * my + SSIM_C1) * (2.0 * sxy + SSIM_C2);
            let d = (mx * mx + my * my + SSIM_C1) * (sx + sy + SSIM_C2);
            ((1.0 - n / d) / 2.0).clamp(0.0, 1.0)
        })
        .collect()
}

/// Per pixel, how far an f32 SSIM loss of images in [0, 1] may lie from [`ssim_loss`]:
/// `1e-6 + 8 eps / (sx + sy + C2)` with the f64 variances. Derivation: every window moment is
/// a sum of nine products of values in [0, 1], so its f32 error is a few `eps` (at most
/// `4 eps` with the roundings of the products, the sum and the division); the variances and
/// the covariance inherit twice that from `E[x^2] - mx^2`. Both factors of the ratio's error
/// divide by the denominator's `sx + sy + C2` (the numerator's luminance factor is at most
/// the denominator's), so `n / d` is off by at most `16 eps / (sx + sy + C2)` and the loss,
/// `(1 - n / d) / 2`, by half that. Where the window is flat the bound is `8 eps / C2`,
/// about 1e-3. A fixed 1e-5 was exceeded (by 1.03e-5) on proptest's shrunk case, now a test of
/// its own in `properties.rs`.
pub fn ssim_loss_f32_tolerance(x: &Image, y: &Image) -> Vec<f64> {
    let eps = f32::EPSILON as f64;
    ssim_moments(x, y)
        .into_iter()
        .map(|[mx, my, xx, yy, _]| {
            let variances = (xx - mx * mx) + (yy - my * my);
            1e-6 + 8.0 * eps / (variances.max(0.0) + SSIM_C2)
        })
        .collect()
}

/// The plain (unweighted) structure-contrast SSIM loss without luminance on the VALID
/// region: what the weighted SSIM gives for a constant weight.
pub fn valid_ssim_without_luminance(x: &Image, y: &Image, c2: f64) -> Vec<f64> {
    let [bs, cs, hs, ws] = x.shape;
    let mut out = Vec::new();
    for b in 0..bs {
        for c in 0..cs {
            for h in 0..hs - 2 {
                for w in 0..ws - 2 {
                    let mut m = [0.0f64; 5];
                    for dy in 0..3 {
                        for dx in 0..3 {
                            let (a, e) = (x.at(b, c, h + dy, w + dx), y.at(b, c, h + dy, w + dx));
                            for (slot, v) in m.iter_mut().zip([a, e, a * a, e * e, a * e]) {
                                *slot += v / 9.0;
                            }
                        }
                    }
                    let [mx, my, xx, yy, xy] = m;
                    let (sx, sy, sxy) = (xx - mx * mx, yy - my * my, xy - mx * my);
                    out.push(((1.0 - (2.0 * sxy + c2) / (sx + sy + c2)) / 2.0).clamp(0.0, 1.0));
                }
            }
        }
    }
    out
}

/// The depth-proximity weight, f64, per reference-semantics.md 2.3 steps 3-6.
pub fn depth_error_weight(
    shape: [usize; 4],
    warped: &[f32],
    sampled: &[f32],
    valid: &[f32],
) -> Vec<f64> {
    let per_image = shape[2] * shape[3];
    let mut out = Vec::with_capacity(warped.len());
    for b in 0..shape[0] {
        let range = b * per_image..(b + 1) * per_image;
        let (mut sum, mut count) = (0.0f64, 0.0f64);
        for i in range.clone() {
            let delta = sampled[i] as f64 - warped[i] as f64;
            if valid[i] == 1.0 && warped[i] < sampled[i] {
                sum += delta * delta;
                count += 1.0;
            }
        }
        let m2 = sum / (count + 1.0) + 1e-4;
        for i in range {
            let delta = sampled[i] as f64 - warped[i] as f64;
            out.push(m2 / (delta * delta + m2) * valid[i] as f64);
        }
    }
    out
}

/// depth_and_motion_learning's weighted SSIM with c1 = infinity, f64: `(out, avg_weight)`
/// flattened NCHW over the valid region. `weight` is `[B,1,H,W]`.
pub fn weighted_ssim(
    x: &Image,
    y: &Image,
    weight: &Image,
    c2: f64,
    eps: f64,
) -> (Vec<f64>, Vec<f64>) {
    let [bs, cs, hs, ws] = x.shape;
    let (mut out, mut avg_weight) = (Vec::new(), Vec::new());
    let window = |h: usize, w: usize, f: &dyn Fn(usize, usize) -> f64| {
        let mut sum = 0.0;
        for dy in 0..3 {
            for dx in 0..3 {
                sum += f(h + dy, w + dx);
            }
        }
        sum / 9.0
    };
    for b in 0..bs {
        for h in 0..hs - 2 {
            for w in 0..ws - 2 {
                avg_weight.push(window(h, w, &|r, c| weight.at(b, 0, r, c)));
            }
        }
    }
    for b in 0..bs {
        for c in 0..cs {
            for h in 0..hs - 2 {
                for w in 0..ws - 2 {
                    let w_bar = window(h, w, &|r, q| weight.at(b, 0, r, q));
                    let wavg = |f: &dyn Fn(usize, usize) -> f64| {
                        window(h, w, &|r, q| f(r, q) * (weight.at(b, 0, r, q) + eps))
                            / (w_bar + eps)
                    };
                    let mx = wavg(&|r, q| x.at(b, c, r, q));
                    let my = wavg(&|r, q| y.at(b, c, r, q));
                    let sx = wavg(&|r, q| x.at(b, c, r, q).powi(2)) - mx * mx;
                    let sy = wavg(&|r, q| y.at(b, c, r, q).powi(2)) - my * my;
                    let sxy = wavg(&|r, q| x.at(b, c, r, q) * y.at(b, c, r, q)) - mx * my;
                    let ssim = (2.0 * sxy + c2) / (sx + sy + c2);
                    out.push(((1.0 - ssim) / 2.0).clamp(0.0, 1.0));
                }
            }
        }
    }
    (out, avg_weight)
}

/// monodepth2's edge-aware smoothness, f64, for one disparity channel.
pub fn edge_aware_smoothness(disp: &Image, image: &Image) -> f64 {
    let [bs, cs, hs, ws] = image.shape;
    let (mut sx, mut sy) = (0.0, 0.0);
    for b in 0..bs {
        for h in 0..hs {
            for w in 0..ws {
                let grad = |h2: usize, w2: usize| {
                    let g = (0..cs).map(|c| (image.at(b, c, h, w) - image.at(b, c, h2, w2)).abs());
                    let g = g.sum::<f64>() / cs as f64;
                    (disp.at(b, 0, h, w) - disp.at(b, 0, h2, w2)).abs() * (-g).exp()
                };
                if w + 1 < ws {
                    sx += grad(h, w + 1);
                }
                if h + 1 < hs {
                    sy += grad(h + 1, w);
                }
            }
        }
    }
    sx / (bs * hs * (ws - 1)) as f64 + sy / (bs * (hs - 1) * ws) as f64
}
