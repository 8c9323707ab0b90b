//! Deformable convolution: the shared-corners and composed kernels equal burn's
//! `deform_conv2d` (values and gradients), the shared-corners kernel gives the same bits on 1
//! and 2 threads, and an untrained deformable ResNet computes its ResNet.

use burn::module::Param;
use burn::tensor::module::deform_conv2d;
use burn::tensor::ops::DeformConvOptions;
use burn::tensor::{Device, Tensor, TensorData};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::nn::deform_kernel::deform_conv2d_shared_corners;
use monodepth_repro::nn::deformable::deform_conv2d_composed;
use monodepth_repro::nn::resnet::ResNetEncoder;
use monodepth_repro::nn::{DeformableKernel, ResNetConfig};

/// f32 rounding of two summation orders over <= 200 terms of size ~1.
const VALUE_TOL: f32 = 2e-5;

fn random(shape: [usize; 4], stream: &str, lo: f32, hi: f32, device: &Device) -> Tensor<4> {
    let n = shape.iter().product();
    let values = uniform_vec(&mut rng(5, stream, 0), n, lo, hi);
    Tensor::from_data(TensorData::new(values, shape), device)
}

fn max_abs_diff<const D: usize>(a: Tensor<D>, b: Tensor<D>) -> f32 {
    (a - b).abs().flatten::<1>(0, D - 1).max().into_scalar::<f32>()
}

/// Values and the gradients of x, offset and weight.
type Outputs = (Tensor<4>, Tensor<4>, Tensor<4>, Tensor<4>);

/// One kernel on one layer geometry (stride, padding, dilation, height, width).
fn run(kernel: DeformableKernel, (stride, padding, dilation, h, w): Geometry) -> Outputs {
    let device = autodiff_device();
    let (cin, cout) = (3, 4);
    let out_h = (h + 2 * padding - 2 * dilation - 1) / stride + 1;
    let out_w = (w + 2 * padding - 2 * dilation - 1) / stride + 1;
    let x = random([2, cin, h, w], "x", -1.0, 1.0, &device);
    // Offsets up to 2.5 px push some taps outside the image (zeros padding is exercised).
    let offset = random([2, 18, out_h, out_w], "offset", -2.5, 2.5, &device);
    let weight = random([cout, cin, 3, 3], "weight", -0.5, 0.5, &device);
    let bias = Tensor::<1>::from_floats([0.1, -0.2, 0.3, 0.0], &device);
    let x = x.detach().require_grad();
    let offset = offset.detach().require_grad();
    let weight = weight.detach().require_grad();
    let (s, p, d) = ([stride; 2], [padding; 2], [dilation; 2]);
    let y = match kernel {
        DeformableKernel::Composed => {
            deform_conv2d_composed(x.clone(), offset.clone(), weight.clone(), Some(bias), s, p, d)
        }
        DeformableKernel::SharedCorners => {
            deform_conv2d_shared_corners(x.clone(), offset.clone(), weight.clone(), s, p, d)
                + bias.reshape([1, cout, 1, 1])
        }
        DeformableKernel::Burn => deform_conv2d(
            x.clone(),
            offset.clone(),
            weight.clone(),
            None,
            Some(bias),
            DeformConvOptions::new(s, p, d, 1, 1),
        ),
    };
    // A non-uniform upstream gradient.
    let probe = random(y.dims(), "probe", -1.0, 1.0, &device);
    let grads = (y.clone() * probe).sum().backward();
    (
        y.inner(),
        x.grad(&grads).expect("x grad"),
        offset.grad(&grads).expect("offset grad"),
        weight.grad(&grads).expect("weight grad"),
    )
}

/// (stride, padding, dilation, height, width).
type Geometry = (usize, usize, usize, usize, usize);

const GEOMETRIES: [Geometry; 4] =
    [(1, 1, 1, 7, 9), (2, 1, 1, 8, 10), (1, 0, 1, 6, 5), (1, 2, 2, 7, 8)];

#[test]
fn fast_deformable_kernels_equal_burn_values_and_gradients() {
    for kernel in [DeformableKernel::SharedCorners, DeformableKernel::Composed] {
        for geometry in GEOMETRIES {
            let (y1, gx1, go1, gw1) = run(kernel, geometry);
            let (y2, gx2, go2, gw2) = run(DeformableKernel::Burn, geometry);
            let diffs = [
                max_abs_diff(y1, y2),
                max_abs_diff(gx1, gx2),
                max_abs_diff(go1, go2),
                max_abs_diff(gw1, gw2),
            ];
            for (what, d) in ["values", "x grad", "offset grad", "weight grad"].iter().zip(diffs) {
                assert!(d <= VALUE_TOL * 10.0, "{kernel:?} {geometry:?}: {what} differ by {d}");
            }
        }
    }
}

#[test]
fn shared_corners_kernel_gives_the_same_bits_on_one_and_two_threads() {
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let (y, gx, go, gw) =
            pool.install(|| run(DeformableKernel::SharedCorners, (1, 1, 1, 33, 47)));
        [y, gx, go, gw].map(|t| t.into_data().as_bytes().to_vec())
    };
    assert_eq!(on(1), on(2), "values or gradients differ between 1 and 2 threads");
}

fn copy_weights(from: &ResNetEncoder, to: &mut ResNetEncoder) {
    // Same field structure: copy every conv and batch norm weight the ResNet has.
    to.conv1.weight = Param::from_tensor(from.conv1.weight.val());
    for (a_stage, b_stage) in from.stages().into_iter().zip([
        &mut to.layer1,
        &mut to.layer2,
        &mut to.layer3,
        &mut to.layer4,
    ]) {
        for (a, b) in a_stage.iter().zip(b_stage.iter_mut()) {
            b.conv1.weight = Param::from_tensor(a.conv1.weight.val());
            b.conv2.weight = Param::from_tensor(a.conv2.weight.val());
            if let (Some(ac), Some(bc)) = (&a.conv3, &mut b.conv3) {
                bc.weight = Param::from_tensor(ac.weight.val());
            }
            if let (Some(ad), Some(bd)) = (&a.downsample, &mut b.downsample) {
                bd.conv.weight = Param::from_tensor(ad.conv.weight.val());
            }
        }
    }
}

#[test]
fn untrained_deresnet_equals_its_resnet() {
    let device = default_device();
    let images = random([1, 3, 64, 96], "images", 0.0, 1.0, &device);
    for (plain, kernels) in [
        (
            ResNetConfig::resnet18(),
            vec![
                DeformableKernel::SharedCorners,
                DeformableKernel::Composed,
                DeformableKernel::Burn,
            ],
        ),
        (
            ResNetConfig::resnet50().with_base_width(16),
            vec![DeformableKernel::SharedCorners, DeformableKernel::Composed],
        ),
    ] {
        let resnet = plain.init(&device);
        let reference = resnet.forward(images.clone());
        for kernel in kernels {
            let mut deformable = plain.clone().deformable(kernel).init(&device);
            copy_weights(&resnet, &mut deformable);
            let features = deformable.forward(images.clone());
            for (i, (a, b)) in reference.iter().zip(features).enumerate() {
                let scale = a.clone().abs().flatten::<1>(0, 3).max().into_scalar::<f32>().max(1.0);
                let d = max_abs_diff(a.clone(), b);
                assert!(
                    d <= 1e-4 * scale,
                    "{kernel:?} f{i}: deformable differs from plain by {d} (scale {scale})"
                );
            }
        }
    }
}

#[test]
fn a_non_finite_offset_poisons_the_output_instead_of_vanishing() {
    let device = default_device();
    let x = random([1, 2, 5, 6], "x", -1.0, 1.0, &device);
    let weight = random([3, 2, 3, 3], "weight", -0.5, 0.5, &device);
    let mut offsets = vec![0.0f32; 18 * 5 * 6];
    offsets[7] = f32::NAN;
    let offset = Tensor::<4>::from_data(TensorData::new(offsets, [1, 18, 5, 6]), &device);
    let y = deform_conv2d_shared_corners(x, offset, weight, [1, 1], [1, 1], [1, 1]);
    let values = y.into_data().try_to_vec::<f32>().unwrap();
    // Output pixel 7 of every output channel read the NaN tap; the others did not.
    let nan: Vec<usize> = (0..values.len()).filter(|&i| values[i].is_nan()).collect();
    assert_eq!(nan, vec![7, 37, 67], "NaN outputs at {nan:?}");
}
