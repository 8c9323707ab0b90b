//! monodepth2's photometric error (SSIM and L1) as one fused pass with a hand-written
//! backward, for the flex autodiff backend the crate trains on.
//!
//! # Why
//! [`photometric_error`] composes the error from about forty small tensor operations
//! (reflection pads, nine shifted slices per box mean, products, the SSIM ratio, the clamp,
//! two channel means), and autodiff records every one of them: per training step that is 16
//! calls (2 sources and 2 identity errors at 4 scales) at full resolution. Here the forward is
//! one pass over the pixels and the backward is the analytic gradient in two passes.
//!
//! # Same values
//! The forward performs, per pixel, the same f32 operations in the same order as the
//! composition (box sums in row-major window order, then `/ 9`, the SSIM formula term by term,
//! the channel sums from 0 in channel order, then `/ C`), so it returns the composition's bits
//! (checked by the tests). The backward is the same derivative summed in another order, so
//! gradients agree to float rounding.
//!
//! # Backward
//! With `S = n / d` the SSIM of one pixel and channel (see [`super::photometric::ssim_loss`]),
//! the gradient by the box sums of the window is a per-pixel coefficient for each of the five
//! moments; every window element `(x_q, y_q)` then receives
//! `A_x + 2 x_q B + y_q C` (and `A_y + 2 y_q B + x_q C` for the target). Summing those over the
//! windows that contain a pixel is the adjoint of the reflected 3x3 box sum, done separably:
//! along the row (in the same task as the coefficients) and then along the column.
//!
//! # Determinism
//! Every output element is written by exactly one rayon task, which sums in a fixed order
//! (window order, channels ascending, adjoint contributions by ascending output index), so
//! results do not depend on the thread count.

use burn::tensor::{DType, Device, Tensor, TensorData};
use burn_autodiff::NodeId;
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops};
use burn_flex::{Flex, FlexTensor};
use rayon::prelude::*;

use crate::kernel::{AdTensor, Placed, place, record};

use super::check;
use super::photometric::{PhotometricMix, SSIM_C1, SSIM_C2, photometric_error};

/// Shapes and weights of one call.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Geometry {
    batch: usize,
    channels: usize,
    height: usize,
    width: usize,
    /// Weight of the SSIM term (f32, as the composition rounds it).
    alpha: f32,
    /// Weight of the L1 term, `1 - alpha` rounded from f64.
    beta: f32,
}

impl Geometry {
    fn plane(&self) -> usize {
        self.height * self.width
    }
}

/// The unpadded index of padded index `p` (`0..n + 2`) under reflection padding of 1:
/// `-1 -> 1` and `n -> n - 2` (the edge is not repeated; [`crate::kernel::reflect`]).
fn reflect(p: usize, n: usize) -> usize {
    crate::kernel::reflect(p, 1, n)
}

/// For every output index `r` of an axis of length `n`, the three unpadded indices its 3x3
/// window reads, in window order.
fn windows(n: usize) -> Vec<[usize; 3]> {
    (0..n).map(|r| [reflect(r, n), reflect(r + 1, n), reflect(r + 2, n)]).collect()
}

/// The adjoint of [`windows`] as a compressed list: for every unpadded index `i`, the output
/// indices whose window reads `i` (with multiplicity, ascending), at
/// `index[start[i]..start[i + 1]]`.
struct Adjoint {
    start: Vec<usize>,
    index: Vec<usize>,
}

impl Adjoint {
    fn new(n: usize) -> Self {
        let mut lists = vec![Vec::new(); n];
        for (r, window) in windows(n).iter().enumerate() {
            for &i in window {
                lists[i].push(r);
            }
        }
        let mut start = vec![0];
        let mut index = Vec::new();
        for list in lists {
            index.extend(list);
            start.push(index.len());
        }
        Adjoint { start, index }
    }

    fn of(&self, i: usize) -> &[usize] {
        &self.index[self.start[i]..self.start[i + 1]]
    }
}

/// The SSIM terms of one row of one channel plane, one entry per column: the intermediate
/// values the derivative needs (structure of arrays, so the loops vectorise).
struct Row {
    mu_x: Vec<f32>,
    mu_y: Vec<f32>,
    n1: Vec<f32>,
    n2: Vec<f32>,
    d1: Vec<f32>,
    d2: Vec<f32>,
    /// `n / d`.
    ratio: Vec<f32>,
    /// `(1 - n / d) / 2` before the clamp.
    raw: Vec<f32>,
    /// Scratch: the five box sums.
    sums: [Vec<f32>; 5],
}

impl Row {
    fn new(width: usize) -> Self {
        let v = || vec![0f32; width];
        Row {
            mu_x: v(),
            mu_y: v(),
            n1: v(),
            n2: v(),
            d1: v(),
            d2: v(),
            ratio: v(),
            raw: v(),
            sums: [v(), v(), v(), v(), v()],
        }
    }

    /// The terms of output row `r` of the planes `x`, `y` (`H x W`), in the composition's
    /// order: each box sum adds the nine window elements in row-major window order.
    fn compute(
        &mut self,
        x: &[f32],
        y: &[f32],
        width: usize,
        rows: [usize; 3],
        cols: &[[usize; 3]],
    ) {
        let w = width;
        let [sx, sy, sxx, syy, sxy] = &mut self.sums;
        let (sx, sy, sxx, syy, sxy) =
            (&mut sx[..w], &mut sy[..w], &mut sxx[..w], &mut syy[..w], &mut sxy[..w]);
        // The first and last columns read reflected neighbours: one pixel at a time.
        let mut edge = |s: usize| {
            let at = |k: usize| rows[k / 3] * w + cols[s][k % 3];
            let (a, b) = (x[at(0)], y[at(0)]);
            let mut acc = [a, b, a * a, b * b, a * b];
            for k in 1..9 {
                let (a, b) = (x[at(k)], y[at(k)]);
                for (m, v) in acc.iter_mut().zip([a, b, a * a, b * b, a * b]) {
                    *m += v;
                }
            }
            [sx[s], sy[s], sxx[s], syy[s], sxy[s]] = acc;
        };
        edge(0);
        edge(w - 1);
        // Columns 1..w-1 read columns s-1, s, s+1: window element k is a shifted slice.
        let inner = w - 2;
        for k in 0..9 {
            let (row, dx) = (rows[k / 3] * w, k % 3);
            let xs = &x[row + dx..][..inner];
            let ys = &y[row + dx..][..inner];
            let (sx, sy) = (&mut sx[1..w - 1], &mut sy[1..w - 1]);
            let (sxx, syy, sxy) = (&mut sxx[1..w - 1], &mut syy[1..w - 1], &mut sxy[1..w - 1]);
            if k == 0 {
                for t in 0..inner {
                    let (a, b) = (xs[t], ys[t]);
                    (sx[t], sy[t], sxx[t], syy[t], sxy[t]) = (a, b, a * a, b * b, a * b);
                }
            } else {
                for t in 0..inner {
                    let (a, b) = (xs[t], ys[t]);
                    sx[t] += a;
                    sy[t] += b;
                    sxx[t] += a * a;
                    syy[t] += b * b;
                    sxy[t] += a * b;
                }
            }
        }
        let (mu_x, mu_y) = (&mut self.mu_x[..w], &mut self.mu_y[..w]);
        let (n1, n2, d1, d2) =
            (&mut self.n1[..w], &mut self.n2[..w], &mut self.d1[..w], &mut self.d2[..w]);
        let (ratio, raw) = (&mut self.ratio[..w], &mut self.raw[..w]);
        for s in 0..w {
            let mx = sx[s] / 9.0;
            let my = sy[s] / 9.0;
            let mx_sq = mx * mx;
            let my_sq = my * my;
            let mxy = mx * my;
            let sigma_x = sxx[s] / 9.0 - mx_sq;
            let sigma_y = syy[s] / 9.0 - my_sq;
            let sigma_xy = sxy[s] / 9.0 - mxy;
            let a1 = mxy * 2.0 + SSIM_C1;
            let a2 = sigma_xy * 2.0 + SSIM_C2;
            let b1 = (mx_sq + my_sq) + SSIM_C1;
            let b2 = (sigma_x + sigma_y) + SSIM_C2;
            let q = (a1 * a2) / (b1 * b2);
            (mu_x[s], mu_y[s], n1[s], n2[s], d1[s], d2[s]) = (mx, my, a1, a2, b1, b2);
            ratio[s] = q;
            raw[s] = (-q + 1.0) / 2.0;
        }
    }
}

/// The SSIM loss: `raw` clamped to `[0, 1]` (as burn's clamp: a NaN stays).
fn clamped(raw: f32) -> f32 {
    raw.clamp(0.0, 1.0)
}

/// Whether the clamp passes the gradient: burn's clamp masks only `raw > 1` and `raw < 0`
/// (its bounds and NaN pass).
fn passes(raw: f32) -> bool {
    (0.0..=1.0).contains(&raw) || raw.is_nan()
}

/// The forward pass on host data: `[B, 1, H, W]` from `[B, C, H, W]` inputs.
fn forward(g: &Geometry, pred: &[f32], target: &[f32]) -> Vec<f32> {
    let (rows, cols) = (windows(g.height), windows(g.width));
    let (plane, w) = (g.plane(), g.width);
    let channels = g.channels as f32;
    let mut out = vec![0f32; g.batch * plane];
    out.par_chunks_mut(w).enumerate().for_each(|(br, out)| {
        let (b, r) = (br / g.height, br % g.height);
        let mut terms = Row::new(w);
        let mut ssim = vec![0f32; w];
        let mut l1 = vec![0f32; w];
        for c in 0..g.channels {
            let x = &pred[(b * g.channels + c) * plane..][..plane];
            let y = &target[(b * g.channels + c) * plane..][..plane];
            terms.compute(x, y, w, rows[r], &cols);
            let (xr, yr) = (&x[r * w..][..w], &y[r * w..][..w]);
            for s in 0..w {
                ssim[s] += clamped(terms.raw[s]);
                l1[s] += (yr[s] - xr[s]).abs();
            }
        }
        for s in 0..w {
            out[s] = (ssim[s] / channels) * g.alpha + (l1[s] / channels) * g.beta;
        }
    });
    out
}

/// burn's `sign` on flex: 0 at 0 (so `|x|` has derivative 0 there) and at NaN.
fn sign(v: f32) -> f32 {
    if v.is_nan() || v == 0.0 { 0.0 } else { 1.0f32.copysign(v) }
}

/// The adjoint of the column windows applied to one row: `out[j] = sum of row[s]` over the
/// output columns `s` whose window reads column `j`, ascending.
fn row_adjoint(adjoint: &Adjoint, row: &[f32], out: &mut [f32]) {
    let w = row.len();
    // Columns 2..w-2 are read by s = j-1, j, j+1 only; the others also through reflection.
    let plain = if w >= 5 { 2..w - 2 } else { 0..0 };
    for j in (0..w).filter(|j| !plain.contains(j)) {
        let mut sum = 0f32;
        for &s in adjoint.of(j) {
            sum += row[s];
        }
        out[j] = sum;
    }
    if !plain.is_empty() {
        let (a, b, c) = (&row[1..w - 3], &row[2..w - 2], &row[3..w - 1]);
        for (t, o) in out[plain].iter_mut().enumerate() {
            *o = (a[t] + b[t]) + c[t];
        }
    }
}

/// The four coefficient maps `[A_x, A_y, B, C]`, each `[B, C, H, W]`, already summed along
/// the rows by the adjoint of the column windows (see the module doc).
fn coefficient_maps(g: &Geometry, pred: &[f32], target: &[f32], grad: &[f32]) -> [Vec<f32>; 4] {
    let (rows, cols) = (windows(g.height), windows(g.width));
    let adjoint = Adjoint::new(g.width);
    let (plane, w) = (g.plane(), g.width);
    let channels = g.channels as f32;
    let n = g.batch * g.channels * plane;
    let mut maps = [vec![0f32; n], vec![0f32; n], vec![0f32; n], vec![0f32; n]];
    let [m0, m1, m2, m3] = &mut maps;
    m0.par_chunks_mut(w)
        .zip(m1.par_chunks_mut(w))
        .zip(m2.par_chunks_mut(w).zip(m3.par_chunks_mut(w)))
        .enumerate()
        .for_each(|(bcr, ((o0, o1), (o2, o3)))| {
            let (bc, r) = (bcr / g.height, bcr % g.height);
            let b = bc / g.channels;
            let x = &pred[bc * plane..][..plane];
            let y = &target[bc * plane..][..plane];
            let upstream = &grad[(b * g.height + r) * w..][..w];
            let mut t = Row::new(w);
            t.compute(x, y, w, rows[r], &cols);
            let mut k = [vec![0f32; w], vec![0f32; w], vec![0f32; w], vec![0f32; w]];
            let [k0, k1, k2, k3] = &mut k;
            for s in 0..w {
                let g_loss = (upstream[s] * g.alpha) / channels;
                let g_ratio = if passes(t.raw[s]) { -(g_loss / 2.0) } else { 0.0 };
                let d = t.d1[s] * t.d2[s];
                let g_n = g_ratio / d;
                let g_d = -(g_ratio * t.ratio[s]) / d;
                let g_n1 = g_n * t.n2[s];
                let g_n2 = g_n * t.n1[s];
                let g_d1 = g_d * t.d2[s];
                let g_d2 = g_d * t.d1[s];
                // n1 = 2 mu_x mu_y + C1, n2 = 2 (avg(xy) - mu_x mu_y) + C2,
                // d1 = mu_x^2 + mu_y^2 + C1, d2 = avg(x^2) - mu_x^2 + avg(y^2) - mu_y^2 + C2.
                let g_sigma_xy = 2.0 * g_n2;
                let g_mu_xy = 2.0 * g_n1 - g_sigma_xy;
                let g_mu_sq = g_d1 - g_d2;
                let (mx, my) = (t.mu_x[s], t.mu_y[s]);
                k0[s] = (my * g_mu_xy + 2.0 * mx * g_mu_sq) / 9.0;
                k1[s] = (mx * g_mu_xy + 2.0 * my * g_mu_sq) / 9.0;
                k2[s] = 2.0 * g_d2 / 9.0;
                k3[s] = g_sigma_xy / 9.0;
            }
            for (coefficients, out) in k.iter().zip([o0, o1, o2, o3]) {
                row_adjoint(&adjoint, coefficients, out);
            }
        });
    maps
}

/// Which input a gradient is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Input {
    Pred,
    Target,
}

/// The gradient of one input `[B, C, H, W]` from the row-summed coefficient maps: the
/// adjoint of the row windows, then `A + own B + other C` and the L1 term.
fn input_gradient(
    g: &Geometry,
    input: Input,
    pred: &[f32],
    target: &[f32],
    grad: &[f32],
    maps: &[Vec<f32>; 4],
) -> Vec<f32> {
    let adjoint = Adjoint::new(g.height);
    let (plane, w) = (g.plane(), g.width);
    let channels = g.channels as f32;
    let (own, other, a, l1_sign) = match input {
        Input::Pred => (pred, target, 0, -1.0f32),
        Input::Target => (target, pred, 1, 1.0f32),
    };
    let mut out = vec![0f32; g.batch * g.channels * plane];
    out.par_chunks_mut(w).enumerate().for_each(|(bci, out)| {
        let (bc, i) = (bci / g.height, bci % g.height);
        let b = bc / g.channels;
        let upstream = &grad[(b * g.height + i) * w..][..w];
        let base = bc * plane + i * w;
        let mut sum = [vec![0f32; w], vec![0f32; w], vec![0f32; w]];
        for (acc, map) in sum.iter_mut().zip([&maps[a], &maps[2], &maps[3]]) {
            for &r in adjoint.of(i) {
                let row = &map[bc * plane + r * w..][..w];
                for (acc, v) in acc.iter_mut().zip(row) {
                    *acc += v;
                }
            }
        }
        let [sa, sb, sc] = &sum;
        let (own, other) = (&own[base..][..w], &other[base..][..w]);
        let (p, t) = (&pred[base..][..w], &target[base..][..w]);
        for j in 0..w {
            let ssim = (sa[j] + own[j] * sb[j]) + other[j] * sc[j];
            let g_l1 = (upstream[j] * g.beta) / channels;
            out[j] = ssim + l1_sign * (g_l1 * sign(t[j] - p[j]));
        }
    });
    out
}

fn host(t: FlexTensor) -> Vec<f32> {
    Tensor::<4>::from_primitive::<Flex>(t).into_data().try_to_vec::<f32>().expect("f32 tensor")
}

fn unhost(g: &Geometry, data: Vec<f32>, channels: usize, device: &Device) -> FlexTensor {
    let shape = [g.batch, channels, g.height, g.width];
    Tensor::<4>::from_data(TensorData::new(data, shape), device)
        .try_into_primitive::<Flex>()
        .expect("a flex tensor")
}

#[derive(Debug)]
struct PhotometricBackward;

impl Backward<Flex, 2> for PhotometricBackward {
    type State = (NodeId, NodeId, Geometry);

    fn backward(
        self,
        ops: Ops<Self::State, 2>,
        grads: &mut Gradients,
        checkpointer: &mut Checkpointer,
    ) {
        let [node_pred, node_target] = ops.parents;
        let grad = grads.consume::<Flex>(&ops.node);
        let (pred, target, g) = ops.state;
        let device = Tensor::<4>::from_primitive::<Flex>(grad.clone()).device();
        let pred = host(checkpointer.retrieve_node_output::<FlexTensor>(pred));
        let target = host(checkpointer.retrieve_node_output::<FlexTensor>(target));
        let grad = host(grad);
        let maps = coefficient_maps(&g, &pred, &target, &grad);
        for (node, input) in [(node_pred, Input::Pred), (node_target, Input::Target)] {
            if let Some(node) = node {
                let gradient = input_gradient(&g, input, &pred, &target, &grad, &maps);
                grads.register::<Flex>(node.id, unhost(&g, gradient, g.channels, &device));
            }
        }
    }
}

/// monodepth2's per-pixel photometric error, fused into one pass with an analytic backward
/// on the flex autodiff backend; elsewhere the composition [`photometric_error`].
///
/// # Formula
/// The one of [`photometric_error`]:
/// ```text
/// l1   = mean over channels of |target - pred|
/// ssim = mean over channels of ssim_loss(pred, target)
/// out  = alpha ssim + (1 - alpha) l1        (SsimAndL1 { alpha })
/// out  = l1                                 (L1Only: the composition)
/// ```
/// The gradient is that of the composition: through the reflected indices of the padding,
/// zero where the clamp of the SSIM map is active (`raw < 0` or `raw > 1`, as burn masks),
/// and `sign(target - pred)` with `sign(0) = 0` for the L1 term (burn's `abs` backward).
///
/// # Shapes
/// `pred`, `target`: `[B,C,H,W]` with H, W >= 2; returns `[B,1,H,W]`.
///
/// # Panics
/// If the shapes differ, or (with SSIM) H or W is below 2.
///
/// # Reference
/// monodepth2 `trainer.py Trainer.compute_reprojection_loss` (reference-semantics.md 2.2),
/// as [`photometric_error`].
///
/// # Difference
/// None in the values: on flex autodiff with f32 tensors and `SsimAndL1` the forward
/// computes the composition's operations in its order (same bits); the gradient sums the
/// same derivative in another order (agrees to float rounding, tested against the
/// composition). Any other backend, dtype or mix runs [`photometric_error`] itself.
pub fn photometric_error_fused(
    pred: Tensor<4>,
    target: Tensor<4>,
    mix: PhotometricMix,
) -> Tensor<4> {
    let function = "photometric_error_fused";
    check::same_shape(function, ("pred", &pred), ("target", &target));
    let PhotometricMix::SsimAndL1 { alpha } = mix else {
        return photometric_error(pred, target, mix);
    };
    check::min_spatial(function, "pred", &pred, 2);
    if pred.dtype() != DType::F32 || target.dtype() != DType::F32 {
        return photometric_error(pred, target, mix);
    }
    let (Placed::Tracked(pred_ad), Placed::Tracked(target_ad)) = (place(&pred), place(&target))
    else {
        return photometric_error(pred, target, mix);
    };
    let [batch, channels, height, width] = pred.dims();
    let g = Geometry {
        batch,
        channels,
        height,
        width,
        alpha: alpha as f32,
        beta: (1.0 - alpha) as f32,
    };
    let output = || {
        let (pred, target) = (pred_ad.primitive(), target_ad.primitive());
        let out = forward(&g, &host(pred.clone()), &host(target.clone()));
        let device = Tensor::<4>::from_primitive::<Flex>(pred.clone()).device();
        (unhost(&g, out, 1, &device), ())
    };
    let state = |checkpoint: &mut dyn FnMut(&AdTensor) -> NodeId, ()| {
        (checkpoint(&pred_ad), checkpoint(&target_ad), g)
    };
    record(PhotometricBackward, [pred_ad.node(), target_ad.node()], output, state)
}
