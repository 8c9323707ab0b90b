//! Family `geometry`: properties, an independent sampler oracle, gradients and a snapshot.

use burn::tensor::{DType, Device, Tensor, TensorData};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::determinism::{self, uniform_vec};
use monodepth_repro::ops::geometry::*;
use proptest::prelude::*;

use crate::common::{round_sig, tensor4, values};

fn t3(shape: [usize; 3], data: Vec<f32>, device: &Device) -> Tensor<3> {
    Tensor::from_data(TensorData::new(data, shape.to_vec()), device)
}

fn intrinsic_tensors(
    batch: usize,
    width: usize,
    height: usize,
    device: &Device,
) -> (Tensor<3>, Tensor<3>) {
    let (k, inv) = kitti_intrinsics(width, height);
    (t3([batch, 4, 4], k.repeat(batch), device), t3([batch, 4, 4], inv.repeat(batch), device))
}

fn matmul4(a: &[f32], b: &[f32]) -> Vec<f64> {
    (0..16)
        .map(|ij| (0..4).map(|k| a[ij / 4 * 4 + k] as f64 * b[k * 4 + ij % 4] as f64).sum())
        .collect()
}

fn config() -> ProptestConfig {
    ProptestConfig { cases: 32, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn rotations_are_orthonormal_with_determinant_one(v in prop::array::uniform3(-3.0f32..3.0)) {
        let rot = values(rot_from_axisangle(t3([1, 1, 3], v.to_vec(), &default_device())));
        let r = |i: usize, j: usize| rot[4 * i + j] as f64;
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| r(i, k) * r(j, k)).sum();
                prop_assert!((dot - (i == j) as u8 as f64).abs() < 1e-5, "R R^T [{}][{}] = {}", i, j, dot);
            }
        }
        let det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0))
            + r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
        prop_assert!((det - 1.0).abs() < 1e-5, "det {}", det);
        prop_assert_eq!(&rot[12..16], &[0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn invert_gives_the_inverse(v in prop::array::uniform3(-1.0f32..1.0), t in prop::array::uniform3(-5.0f32..5.0)) {
        let device = default_device();
        let forward = values(transformation_from_parameters(t3([1, 1, 3], v.to_vec(), &device), t3([1, 1, 3], t.to_vec(), &device), false));
        let inverse = values(transformation_from_parameters(t3([1, 1, 3], v.to_vec(), &device), t3([1, 1, 3], t.to_vec(), &device), true));
        for (index, value) in matmul4(&forward, &inverse).iter().enumerate() {
            let expected = (index % 5 == 0) as u8 as f64;
            prop_assert!((value - expected).abs() < 1e-5, "T T^-1 [{}] = {}", index, value);
        }
    }

    #[test]
    fn backproject_then_project_with_identity_returns_the_pixel_grid(depth in prop::collection::vec(0.5f32..80.0, 12)) {
        let device = default_device();
        let (h, w) = (3, 4);
        let (k, inv_k) = intrinsic_tensors(1, w, h, &device);
        let points = backproject_depth(tensor4([1, 1, h, w], depth, &device), inv_k);
        let (grid, z) = project_3d(points, k, t3([1, 4, 4], identity(), &device), h, w);
        let grid = values(grid);
        for v in 0..h {
            for u in 0..w {
                let i = v * w + u;
                let (gx, gy) = (grid[2 * i] as f64, grid[2 * i + 1] as f64);
                prop_assert!((gx - (2.0 * u as f64 / (w - 1) as f64 - 1.0)).abs() < 1e-5, "gx at ({}, {}) = {}", u, v, gx);
                prop_assert!((gy - (2.0 * v as f64 / (h - 1) as f64 - 1.0)).abs() < 1e-5, "gy at ({}, {}) = {}", u, v, gy);
            }
        }
        prop_assert!(values(z).iter().all(|z| *z > 0.0));
    }

    #[test]
    fn the_identity_warp_returns_the_source_with_aligned_corners(source in prop::collection::vec(0.0f32..1.0, 3 * 20), depth in prop::collection::vec(1.0f32..50.0, 20)) {
        let device = default_device();
        let (h, w) = (4, 5);
        let (k, inv_k) = intrinsic_tensors(1, w, h, &device);
        let warped = inverse_warp(
            tensor4([1, 3, h, w], source.clone(), &device),
            tensor4([1, 1, h, w], depth, &device),
            t3([1, 4, 4], identity(), &device),
            k,
            inv_k,
            CornerAlignment::Aligned,
        );
        for (a, b) in values(warped).iter().zip(&source) {
            prop_assert!((a - b).abs() < 1e-5, "{} vs {}", a, b);
        }
    }
}

fn identity() -> Vec<f32> {
    (0..16).map(|i| (i % 5 == 0) as u8 as f32).collect()
}

/// PyTorch's bilinear `grid_sample`, written out per sample in f64 (reference 6.3).
fn reference_sample(
    image: &[f32],
    (h, w): (usize, usize),
    g: (f32, f32),
    alignment: CornerAlignment,
    padding: Padding,
) -> f64 {
    let unnormalise = |g: f32, size: usize| match alignment {
        CornerAlignment::Aligned => (g as f64 + 1.0) / 2.0 * (size - 1) as f64,
        CornerAlignment::HalfPixel => ((g as f64 + 1.0) * size as f64 - 1.0) / 2.0,
    };
    let (mut x, mut y) = (unnormalise(g.0, w), unnormalise(g.1, h));
    if padding == Padding::Border {
        x = x.clamp(0.0, (w - 1) as f64);
        y = y.clamp(0.0, (h - 1) as f64);
    }
    let (x0, y0) = (x.floor(), y.floor());
    let read = |xi: f64, yi: f64| {
        if xi < 0.0 || yi < 0.0 || xi >= w as f64 || yi >= h as f64 {
            0.0
        } else {
            image[yi as usize * w + xi as usize] as f64
        }
    };
    let (fx, fy) = (x - x0, y - y0);
    read(x0, y0) * (1.0 - fx) * (1.0 - fy)
        + read(x0 + 1.0, y0) * fx * (1.0 - fy)
        + read(x0, y0 + 1.0) * (1.0 - fx) * fy
        + read(x0 + 1.0, y0 + 1.0) * fx * fy
}

#[test]
fn bilinear_sample_matches_pytorch_semantics_for_all_four_conventions() {
    let (h, w) = (5, 7);
    let mut rng = determinism::rng(0, "tests/geometry/sampler", 0);
    let image = uniform_vec(&mut rng, h * w, 0.0, 1.0);
    let mut grid = uniform_vec(&mut rng, 2 * 60, -1.4, 1.4);
    grid.extend([-1.0, -1.0, 1.0, 1.0, 1.0, -1.0, -1.0, 1.0]);
    let samples = grid.len() / 2;
    for alignment in [CornerAlignment::Aligned, CornerAlignment::HalfPixel] {
        for padding in [Padding::Border, Padding::Zeros] {
            for device in [default_device(), autodiff_device()] {
                let out = values(bilinear_sample(
                    tensor4([1, 1, h, w], image.clone(), &device),
                    tensor4([1, 1, samples, 2], grid.clone(), &device),
                    alignment,
                    padding,
                ));
                for (i, got) in out.iter().enumerate() {
                    let want = reference_sample(
                        &image,
                        (h, w),
                        (grid[2 * i], grid[2 * i + 1]),
                        alignment,
                        padding,
                    );
                    assert!(
                        (*got as f64 - want).abs() < 1e-5,
                        "{alignment:?} {padding:?} sample {i}: {got} vs {want}"
                    );
                }
            }
        }
    }
}

/// The warp as a function of (axisangle, translation, depth) in the dtype of the inputs.
fn warp_loss(
    source: Tensor<4>,
    axisangle: Tensor<3>,
    translation: Tensor<3>,
    depth: Tensor<4>,
) -> Tensor<1> {
    let [b, _, h, w] = source.dims();
    let device = source.device();
    let (k, inv_k) = intrinsic_tensors(b, w, h, &device);
    let dtype = source.dtype();
    let transform = transformation_from_parameters(axisangle, translation, false);
    inverse_warp(
        source,
        depth,
        transform,
        k.cast(dtype),
        inv_k.cast(dtype),
        CornerAlignment::Aligned,
    )
    .sum()
}

#[test]
fn inverse_warp_gradients_match_f64_finite_differences() {
    let (h, w) = (4, 6);
    let mut rng = determinism::rng(0, "tests/geometry/gradient", 0);
    let source = uniform_vec(&mut rng, 3 * h * w, 0.0, 1.0);
    let depth = uniform_vec(&mut rng, h * w, 3.0, 10.0);
    let axisangle = vec![0.01f32, -0.02, 0.015];
    let translation = vec![0.05f32, -0.03, 0.1];

    let device = autodiff_device();
    let aa = t3([1, 1, 3], axisangle.clone(), &device).require_grad();
    let tr = t3([1, 1, 3], translation.clone(), &device).require_grad();
    let dp = tensor4([1, 1, h, w], depth.clone(), &device).require_grad();
    let grads = warp_loss(
        tensor4([1, 3, h, w], source.clone(), &device),
        aa.clone(),
        tr.clone(),
        dp.clone(),
    )
    .backward();
    let analytic = [
        values(aa.grad(&grads).unwrap()),
        values(tr.grad(&grads).unwrap()),
        values(dp.grad(&grads).unwrap()),
    ];

    // The same functions in f64, differentiated numerically.
    let flex = default_device();
    let f64s = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
    let loss = |inputs: &[Vec<f64>; 3]| -> f64 {
        let make3 = |d: &Vec<f64>| {
            Tensor::<3>::from_data(TensorData::new(d.clone(), [1, 1, 3]), (&flex, DType::F64))
        };
        let src = Tensor::<4>::from_data(
            TensorData::new(f64s(&source), [1, 3, h, w]),
            (&flex, DType::F64),
        );
        let dep = Tensor::<4>::from_data(
            TensorData::new(inputs[2].clone(), [1, 1, h, w]),
            (&flex, DType::F64),
        );
        let out = warp_loss(src, make3(&inputs[0]), make3(&inputs[1]), dep);
        assert_eq!(out.dtype(), DType::F64, "the finite differences must run in f64");
        out.into_data().convert::<f64>().try_to_vec::<f64>().unwrap()[0]
    };
    let base = [f64s(&axisangle), f64s(&translation), f64s(&depth)];
    for (group, name) in ["axisangle", "translation", "depth"].iter().enumerate() {
        for i in 0..base[group].len() {
            let step = 1e-6;
            let (mut plus, mut minus) = (base.clone(), base.clone());
            plus[group][i] += step;
            minus[group][i] -= step;
            let numeric = (loss(&plus) - loss(&minus)) / (2.0 * step);
            let got = analytic[group][i] as f64;
            assert!(
                (got - numeric).abs() <= 2e-3 * numeric.abs().max(1.0),
                "d/d{name}[{i}]: autodiff {got}, finite difference {numeric}"
            );
        }
    }
}

#[test]
fn the_gradient_at_zero_rotation_is_finite() {
    let device = autodiff_device();
    let v = t3([1, 1, 3], vec![0.0; 3], &device).require_grad();
    let grads = rot_from_axisangle(v.clone()).sum().backward();
    assert!(values(v.grad(&grads).unwrap()).iter().all(|g| g.is_finite()));
}

#[test]
fn snapshot() {
    let device = default_device();
    let rot = values(rot_from_axisangle(t3([1, 1, 3], vec![0.1, -0.2, 0.3], &device)));
    let transform = values(transformation_from_parameters(
        t3([1, 1, 3], vec![0.1, -0.2, 0.3], &device),
        t3([1, 1, 3], vec![1.0, 2.0, 3.0], &device),
        true,
    ));
    let (k, inv) = kitti_intrinsics(640, 192);
    let fmt = |v: &[f32]| v.iter().map(|x| round_sig(*x, 6)).collect::<Vec<_>>().join(" ");
    let out = format!(
        "rot(0.1, -0.2, 0.3) = {}\ninverse transform with t = (1, 2, 3) = {}\nK at 640x192 = {}\nK^-1 = {}\n",
        fmt(&rot),
        fmt(&transform),
        fmt(&k),
        fmt(&inv)
    );
    crate::snapshot!("geometry", out);
}
