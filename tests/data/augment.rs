//! Colour jitter and flip properties.

use monodepth_repro::data::augment::{ColorJitter, JitterOp, apply_jitter, draw_augmentation};
use monodepth_repro::data::image::RgbImage;
use monodepth_repro::data::resize::resize;
use proptest::prelude::*;

fn image(seed: u8) -> RgbImage {
    let bytes: Vec<u8> =
        (0..3 * 6 * 4).map(|i| (i as u8).wrapping_mul(37).wrapping_add(seed)).collect();
    RgbImage::from_rgb8(6, 4, &bytes)
}

const ORDER: [JitterOp; 4] =
    [JitterOp::Brightness, JitterOp::Contrast, JitterOp::Saturation, JitterOp::Hue];

#[test]
fn identity_jitter_is_identity_up_to_rounding() {
    let img = image(3);
    let j = ColorJitter { brightness: 1.0, contrast: 1.0, saturation: 1.0, hue: 0.0, order: ORDER };
    let out = apply_jitter(&img, &j);
    for (a, b) in img.data.iter().zip(&out.data) {
        assert!((a - b).abs() < 1e-5);
    }
}

#[test]
fn brightness_scales_and_saturation_zero_is_grey() {
    let img = image(5);
    let j = ColorJitter { brightness: 0.5, contrast: 1.0, saturation: 0.0, hue: 0.0, order: ORDER };
    let out = apply_jitter(&img, &j);
    let n = img.pixels();
    for i in 0..n {
        let (r, g, b) = (img.data[i] * 0.5, img.data[n + i] * 0.5, img.data[2 * n + i] * 0.5);
        let grey = 0.2989 * r + 0.587 * g + 0.114 * b;
        for c in 0..3 {
            assert!((out.data[c * n + i] - grey).abs() < 1e-5);
        }
    }
}

#[test]
fn flip_twice_is_identity_and_resize_keeps_constant_images() {
    let img = image(1);
    assert_eq!(img.flipped().flipped(), img);
    assert_ne!(img.flipped(), img);
    let flat = RgbImage::from_rgb8(7, 5, &[200; 3 * 7 * 5]);
    let r = resize(&flat, 3, 2);
    assert!(r.data.iter().all(|v| (v - 200.0 / 255.0).abs() < 1e-6));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    #[test]
    fn drawn_parameters_are_in_range(seed in any::<u64>(), epoch in 0u64..100, index in 0u64..10_000) {
        let a = draw_augmentation(seed, epoch, index);
        prop_assert_eq!(a, draw_augmentation(seed, epoch, index));
        if let Some(j) = a.jitter {
            for f in [j.brightness, j.contrast, j.saturation] {
                prop_assert!((0.8..1.2).contains(&f));
            }
            prop_assert!((-0.1..0.1).contains(&j.hue));
            for op in ORDER {
                prop_assert!(j.order.contains(&op));
            }
        }
        let img = image(seed as u8);
        if let Some(j) = a.jitter {
            let out = apply_jitter(&img, &j);
            prop_assert!(out.data.iter().all(|v| (0.0..=1.0).contains(v)));
        }
    }
}
