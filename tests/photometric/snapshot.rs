//! One snapshot of the family's hand-checkable values, rounded to 6 significant digits.

use monodepth_repro::backend::default_device;
use monodepth_repro::ops::photometric::*;

use crate::common::{round_sig, tensor4, values};

fn row(label: &str, values: &[f32]) -> String {
    let text: Vec<String> = values.iter().map(|v| round_sig(*v, 6)).collect();
    format!("{label}: {}\n", text.join(" "))
}

#[test]
fn snapshot() {
    let device = default_device();
    let t = |shape: [usize; 4], v: Vec<f32>| tensor4(shape, v, &device);
    let mut out = String::new();
    // Flat 0.25 vs 0.75: (1 - (2*0.1875 + C1)/(0.0625 + 0.5625 + C1))/2.
    let flat = values(ssim_loss(t([1, 1, 2, 2], vec![0.25; 4]), t([1, 1, 2, 2], vec![0.75; 4])));
    out += &row("ssim_loss flat 0.25 vs 0.75", &flat[..1]);
    let board = vec![1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    let inverse: Vec<f32> = board.iter().map(|v| 1.0 - v).collect();
    let anti = values(ssim_loss(t([1, 1, 3, 3], board.clone()), t([1, 1, 3, 3], inverse.clone())));
    out += &row("ssim_loss checkerboard vs inverse", &anti);
    let pe = values(photometric_error(
        t([1, 3, 2, 2], vec![0.25; 12]),
        t([1, 3, 2, 2], vec![0.75; 12]),
        PhotometricMix::default(),
    ));
    out += &row("photometric_error flat 0.25 vs 0.75", &pe);
    let (wssim, avg) = weighted_ssim(
        t([1, 1, 3, 3], board),
        t([1, 1, 3, 3], inverse),
        t([1, 1, 3, 3], vec![1.0; 9]),
        WEIGHTED_SSIM_C2,
        WEIGHT_EPSILON,
    );
    out += &row(
        "weighted_ssim checkerboard vs inverse (out, avg_weight)",
        &[values(wssim), values(avg)].concat(),
    );
    let weight = values(depth_error_weight(
        t([1, 1, 1, 4], vec![3.0, 5.0, 1.0, 2.0]),
        t([1, 1, 1, 4], vec![3.0, 4.0, 3.0, 9.0]),
        t([1, 1, 1, 4], vec![1.0, 1.0, 1.0, 0.0]),
    ));
    out += &row("depth_error_weight [tie, farther, closer, invalid]", &weight);
    out += &row("mean_normalize [1, 3]", &values(mean_normalize(t([1, 1, 1, 2], vec![1.0, 3.0]))));
    let smooth = values(edge_aware_smoothness(
        t([1, 1, 2, 3], vec![1.0, 1.0, 3.0, 1.0, 1.0, 3.0]),
        t([1, 1, 2, 3], vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0]),
    ));
    out += &row("edge_aware_smoothness, jump on an image edge (1/e)", &smooth);
    crate::snapshot!("photometric", out);
}
