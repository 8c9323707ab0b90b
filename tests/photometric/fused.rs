//! The fused photometric error (`ops::photometric_kernel`) against the composition
//! (`ops::photometric::photometric_error`): the same forward bits, gradients equal to float
//! rounding, the golden tolerance, and the same bits on one and two threads.

use burn::tensor::{DType, Device, Tensor, TensorData};
use monodepth_repro::backend::autodiff_device;
use monodepth_repro::conformance::format::{GoldenFile, ParamValue};
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::ops::photometric::{PhotometricMix, SSIM_C1, SSIM_C2, photometric_error};
use monodepth_repro::ops::photometric_kernel::photometric_error_fused;
use proptest::prelude::*;

use crate::common::{goldens_dir, values};

/// Gradients: the two backward passes sum the same terms in different orders, and the
/// terms cancel (an SSIM gradient is a difference of products of size ~1), so the difference
/// scales with the gradient's size, not each element's: it is bounded by `k * scale` with
/// `scale = max(1, max |gradient|)` of the case. Measured over 300 random shapes x 3 alphas
/// (largest difference / scale): 1.7e-6 for independent images, 1.7e-5 for near-identical
/// ones (more cancellation), 3.8e-6 for identical ones (the composition's rounding noise
/// around an exact 0; the fused gradient is 0 there). Both f32 kernels are 1e-5 (independent)
/// to 1.4e-4 (near-identical) x scale from the f64 gradient, see
/// `fused_is_as_close_to_the_f64_gradient_as_the_composition`.
const GRAD_TOL_INDEPENDENT: f64 = 4e-6;
const GRAD_TOL_NEAR: f64 = 4e-5;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kernel {
    Composed,
    Fused,
}

/// The value and the gradients of pred and (if tracked) target under `sum(out * probe)`.
struct Run {
    value: Vec<f32>,
    grad_pred: Vec<f32>,
    grad_target: Option<Vec<f32>>,
}

fn tensor(shape: [usize; 4], data: &[f32], device: &Device) -> Tensor<4> {
    Tensor::from_data(TensorData::new(data.to_vec(), shape), device)
}

fn run(
    kernel: Kernel,
    shape: [usize; 4],
    (pred, target): (&[f32], &[f32]),
    probe: &[f32],
    alpha: f64,
    track_target: bool,
) -> Run {
    let device = autodiff_device();
    let p = tensor(shape, pred, &device).require_grad();
    let t = tensor(shape, target, &device);
    let t = if track_target { t.require_grad() } else { t };
    let mix = PhotometricMix::SsimAndL1 { alpha };
    let out = match kernel {
        Kernel::Composed => photometric_error(p.clone(), t.clone(), mix),
        Kernel::Fused => photometric_error_fused(p.clone(), t.clone(), mix),
    };
    let [b, _, h, w] = shape;
    let grads = (out.clone() * tensor([b, 1, h, w], probe, &device)).sum().backward();
    Run {
        value: values(out.inner()),
        grad_pred: values(p.grad(&grads).expect("pred grad")),
        grad_target: if track_target {
            Some(values(t.grad(&grads).expect("target grad")))
        } else {
            None
        },
    }
}

/// `max(1, max |e|)` over both expected gradients.
fn scale(run: &Run) -> f64 {
    let target = run.grad_target.iter().flatten();
    run.grad_pred.iter().chain(target).fold(1.0, |m, v| m.max(v.abs() as f64))
}

/// The largest `|a - e|`.
fn max_diff(actual: &[f32], expected: &[f32]) -> f64 {
    assert_eq!(actual.len(), expected.len());
    actual.iter().zip(expected).map(|(a, e)| (*a as f64 - *e as f64).abs()).fold(0.0, f64::max)
}

/// Compares the two kernels: the same value bits, and gradients within `tol * scale`.
/// Returns the largest gradient difference divided by the scale.
fn compare(
    shape: [usize; 4],
    inputs: (&[f32], &[f32]),
    probe: &[f32],
    alpha: f64,
    track_target: bool,
    tol: f64,
) -> f64 {
    let fused = run(Kernel::Fused, shape, inputs, probe, alpha, track_target);
    let composed = run(Kernel::Composed, shape, inputs, probe, alpha, track_target);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&fused.value), bits(&composed.value), "{shape:?} alpha {alpha}: values");
    let mut diff = max_diff(&fused.grad_pred, &composed.grad_pred);
    match (&fused.grad_target, &composed.grad_target) {
        (Some(a), Some(e)) => diff = diff.max(max_diff(a, e)),
        (None, None) => {}
        _ => panic!("only one kernel gave a target gradient"),
    }
    let relative = diff / scale(&composed);
    assert!(
        relative <= tol,
        "{shape:?} alpha {alpha}: gradients differ by {relative:e} x scale (tolerance {tol:e})"
    );
    relative
}

/// Random images in [0, 1]: independent, identical, or the target within 1e-6 of pred.
#[derive(Debug, Clone, Copy)]
enum Pair {
    Independent,
    Identical,
    Near,
}

impl Pair {
    fn tolerance(self) -> f64 {
        match self {
            Pair::Independent => GRAD_TOL_INDEPENDENT,
            Pair::Identical | Pair::Near => GRAD_TOL_NEAR,
        }
    }
}

fn images(shape: [usize; 4], seed: u64, pair: Pair) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let n: usize = shape.iter().product();
    let pred = uniform_vec(&mut rng(seed, "pred", 0), n, 0.0, 1.0);
    let target = match pair {
        Pair::Independent => uniform_vec(&mut rng(seed, "target", 0), n, 0.0, 1.0),
        Pair::Identical => pred.clone(),
        Pair::Near => {
            let noise = uniform_vec(&mut rng(seed, "noise", 0), n, -1e-6, 1e-6);
            pred.iter().zip(noise).map(|(p, e)| p + e).collect()
        }
    };
    let [b, _, h, w] = shape;
    let probe = uniform_vec(&mut rng(seed, "probe", 0), b * h * w, -1.0, 1.0);
    (pred, target, probe)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn fused_equals_composed_in_values_and_gradients(
        b in 1usize..=2,
        c in prop_oneof![Just(3usize), Just(1usize)],
        h in 2usize..=7,
        w in 2usize..=9,
        alpha in prop_oneof![Just(0.85f64), Just(0.0f64), Just(1.0f64)],
        pair in prop_oneof![Just(Pair::Independent), Just(Pair::Identical), Just(Pair::Near)],
        track_target in any::<bool>(),
        seed in 0u64..1_000_000,
    ) {
        let shape = [b, c, h, w];
        let (pred, target, probe) = images(shape, seed, pair);
        compare(shape, (&pred, &target), &probe, alpha, track_target, pair.tolerance());
    }
}

/// The SSIM map before the clamp, per pixel and channel, in f32 as the composition computes
/// it (for finding inputs where the clamp is active, not for comparison).
fn raw_ssim(shape: [usize; 4], x: &[f32], y: &[f32]) -> Vec<f32> {
    let [b, c, h, w] = shape;
    let reflect = |p: isize, n: usize| -> usize {
        if p < 0 {
            1
        } else if p as usize >= n {
            n - 2
        } else {
            p as usize
        }
    };
    let mut out = Vec::new();
    for plane in 0..b * c {
        let (x, y) = (&x[plane * h * w..][..h * w], &y[plane * h * w..][..h * w]);
        for r in 0..h {
            for s in 0..w {
                let mut sums = [0f32; 5];
                for dy in -1..=1isize {
                    for dx in -1..=1isize {
                        let i = reflect(r as isize + dy, h) * w + reflect(s as isize + dx, w);
                        let (a, b) = (x[i], y[i]);
                        for (sum, v) in sums.iter_mut().zip([a, b, a * a, b * b, a * b]) {
                            *sum += v;
                        }
                    }
                }
                let [mx, my, xx, yy, xy] = sums.map(|v| v / 9.0);
                let n = (mx * my * 2.0 + SSIM_C1) * ((xy - mx * my) * 2.0 + SSIM_C2);
                let d =
                    ((mx * mx + my * my) + SSIM_C1) * ((xx - mx * mx) + (yy - my * my) + SSIM_C2);
                out.push((-(n / d) + 1.0) / 2.0);
            }
        }
    }
    out
}

#[test]
fn fused_equals_composed_where_the_clamp_is_active() {
    // Near-identical images: rounding puts n/d above 1 at some pixels (raw < 0, clamped to 0,
    // no gradient) and below 1 at others. Searched over seeds until both occur.
    let shape = [2, 3, 6, 7];
    let mut found = false;
    for seed in 0..200 {
        let (pred, target, probe) = images(shape, seed, Pair::Near);
        let raw = raw_ssim(shape, &pred, &target);
        let clamped = raw.iter().filter(|v| **v < 0.0).count();
        if clamped > 0 && clamped < raw.len() {
            for alpha in [0.85, 1.0] {
                compare(shape, (&pred, &target), &probe, alpha, true, GRAD_TOL_NEAR);
            }
            found = true;
            break;
        }
    }
    assert!(found, "no seed gave an active clamp");
    // Identical images: n/d = 1 exactly, the loss is 0 (the clamp's edge, where burn passes
    // the gradient) and sign(0) = 0 removes the L1 gradient.
    let (pred, _, probe) = images(shape, 7, Pair::Identical);
    assert!(raw_ssim(shape, &pred, &pred).iter().all(|v| *v == 0.0));
    let fused = run(Kernel::Fused, shape, (&pred, &pred), &probe, 0.85, true);
    assert!(fused.value.iter().all(|v| *v == 0.0));
    compare(shape, (&pred, &pred), &probe, 0.85, true, GRAD_TOL_NEAR);
    // The SSIM gradient at its maximum is 0; with sign(0) = 0 the whole gradient is 0.
    assert!(fused.grad_pred.iter().chain(fused.grad_target.iter().flatten()).all(|v| *v == 0.0));
}

#[test]
fn fused_gradients_at_a_training_shape_and_the_measured_error() {
    // One step's image size at the smallest scale's neighbour, kept small for the test time.
    let shape = [2, 3, 16, 56];
    let mut ratio: f64 = 0.0;
    for (seed, pair) in [(1, Pair::Independent), (2, Pair::Near), (3, Pair::Identical)] {
        let (pred, target, probe) = images(shape, seed, pair);
        ratio = ratio.max(compare(shape, (&pred, &target), &probe, 0.85, true, pair.tolerance()));
    }
    eprintln!("fused vs composed at {shape:?}: largest gradient difference {ratio:.3e} x scale");
    // Not the same bits: the fused path ran (a fallback to the composition would give 0).
    assert!(ratio > 0.0, "the gradients are bit-identical: did the fused path run?");
}

#[test]
fn fused_gives_the_same_bits_twice_and_on_one_and_two_threads() {
    let shape = [2, 3, 33, 47];
    let (pred, target, probe) = images(shape, 11, Pair::Independent);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| {
            let r = run(Kernel::Fused, shape, (&pred, &target), &probe, 0.85, true);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            [bits(&r.value), bits(&r.grad_pred), bits(&r.grad_target.expect("tracked"))]
        })
    };
    let one = on(1);
    assert_eq!(one, on(1), "two runs on one thread differ");
    assert_eq!(one, on(2), "one and two threads differ");
}

#[test]
fn fused_passes_the_photometric_error_goldens_on_autodiff() {
    let path = goldens_dir().join("photometric.json");
    let file = GoldenFile::read(&path).expect("photometric goldens");
    let device = autodiff_device();
    let mut checked = 0;
    for case in file.cases.iter().filter(|c| c.function == "photometric_error") {
        let number = |name: &str, default: f64| match case.params.get(name) {
            Some(ParamValue::Number(v)) => *v,
            _ => default,
        };
        let ssim = !matches!(case.params.get("use_ssim"), Some(ParamValue::Bool(false)));
        let mix = if ssim {
            PhotometricMix::SsimAndL1 { alpha: number("alpha", 0.85) }
        } else {
            PhotometricMix::L1Only
        };
        let input = |name: &str| -> Tensor<4> {
            case.inputs[name].to_tensor(&device, name).expect("a rank-4 input").require_grad()
        };
        let out = values(photometric_error_fused(input("pred"), input("target"), mix));
        let expected = &case.outputs["out"].data;
        let tolerance = case.tolerance.expect("a tolerance");
        assert_eq!(out.len(), expected.len(), "{}", case.id);
        for (i, (a, e)) in out.iter().zip(expected).enumerate() {
            assert!(tolerance.accepts(*e, *a), "{} [{i}]: {a} vs golden {e}", case.id);
        }
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} photometric_error cases");
}

/// The gradients of the composition computed in f64 (flex computes in f64 for f64 data; the
/// fused kernel is f32-only and not involved).
fn f64_gradients(
    shape: [usize; 4],
    (pred, target): (&[f32], &[f32]),
    probe: &[f32],
    alpha: f64,
) -> Vec<f64> {
    let device = autodiff_device();
    let t = |s: [usize; 4], v: &[f32]| {
        let v: Vec<f64> = v.iter().map(|x| *x as f64).collect();
        Tensor::<4>::from_data(TensorData::new(v, s), (&device, DType::F64))
    };
    let (p, q) = (t(shape, pred).require_grad(), t(shape, target).require_grad());
    let out = photometric_error(p.clone(), q.clone(), PhotometricMix::SsimAndL1 { alpha });
    let [b, _, h, w] = shape;
    let grads = (out * t([b, 1, h, w], probe)).sum().backward();
    let host = |x: Tensor<4>| x.into_data().convert::<f64>().try_to_vec::<f64>().expect("f64 data");
    let mut all = host(p.grad(&grads).expect("pred grad"));
    all.extend(host(q.grad(&grads).expect("target grad")));
    all
}

#[test]
fn fused_is_as_close_to_the_f64_gradient_as_the_composition() {
    // Measured over 300 random shapes: the two f32 kernels' distances to f64 differ by at
    // most 6% (1.43e-4 against 1.35e-4 x scale at the worst, near-identical images).
    for seed in 0..24u64 {
        let shape = [1 + seed as usize % 2, 3, 2 + seed as usize % 7, 2 + (seed as usize * 5) % 11];
        for pair in [Pair::Independent, Pair::Near] {
            let inputs = images(shape, seed, pair);
            let (pred, target, probe) = (&inputs.0, &inputs.1, &inputs.2);
            let truth = f64_gradients(shape, (pred, target), probe, 0.85);
            let scale = truth.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let distance = |kernel: Kernel| {
                let r = run(kernel, shape, (pred, target), probe, 0.85, true);
                let all = r.grad_pred.iter().chain(r.grad_target.iter().flatten());
                all.zip(&truth).map(|(a, e)| (*a as f64 - e).abs()).fold(0.0, f64::max) / scale
            };
            let (fused, composed) = (distance(Kernel::Fused), distance(Kernel::Composed));
            assert!(
                fused <= 1.25 * composed + 1e-6,
                "{shape:?} {pair:?}: fused {fused:e} x scale from f64, composed {composed:e}"
            );
        }
    }
}
