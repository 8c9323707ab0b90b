//! Deformable convolution: the composed kernel equals burn's `deform_conv2d` (values and
//! gradients), and an untrained deformable ResNet computes its ResNet.

use burn::module::Param;
use burn::tensor::module::deform_conv2d;
use burn::tensor::ops::DeformConvOptions;
use burn::tensor::{Device, Tensor, TensorData};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::determinism::{rng, uniform_vec};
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

/// Both kernels on one layer geometry; returns (value diff, x grad diff, offset grad diff,
/// weight grad diff).
fn compare(stride: usize, padding: usize, h: usize, w: usize) -> [f32; 4] {
    let device = autodiff_device();
    let (cin, cout) = (3, 4);
    let out_h = (h + 2 * padding - 3) / stride + 1;
    let out_w = (w + 2 * padding - 3) / stride + 1;
    let x = random([2, cin, h, w], "x", -1.0, 1.0, &device);
    // Offsets up to 2.5 px push some taps outside the image (zeros padding is exercised).
    let offset = random([2, 18, out_h, out_w], "offset", -2.5, 2.5, &device);
    let weight = random([cout, cin, 3, 3], "weight", -0.5, 0.5, &device);
    let bias = Tensor::<1>::from_floats([0.1, -0.2, 0.3, 0.0], &device);
    let run = |composed: bool| {
        let x = x.clone().detach().require_grad();
        let offset = offset.clone().detach().require_grad();
        let weight = weight.clone().detach().require_grad();
        let y = if composed {
            deform_conv2d_composed(
                x.clone(),
                offset.clone(),
                weight.clone(),
                Some(bias.clone()),
                [stride; 2],
                [padding; 2],
                [1, 1],
            )
        } else {
            deform_conv2d(
                x.clone(),
                offset.clone(),
                weight.clone(),
                None,
                Some(bias.clone()),
                DeformConvOptions::new([stride; 2], [padding; 2], [1, 1], 1, 1),
            )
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
    };
    let (y1, gx1, go1, gw1) = run(true);
    let (y2, gx2, go2, gw2) = run(false);
    [max_abs_diff(y1, y2), max_abs_diff(gx1, gx2), max_abs_diff(go1, go2), max_abs_diff(gw1, gw2)]
}

#[test]
fn composed_deformable_conv_equals_burn_values_and_gradients() {
    for (stride, padding, h, w) in [(1, 1, 7, 9), (2, 1, 8, 10), (1, 0, 6, 5)] {
        let diffs = compare(stride, padding, h, w);
        for (what, d) in ["values", "x grad", "offset grad", "weight grad"].iter().zip(diffs) {
            assert!(d <= VALUE_TOL * 10.0, "stride {stride} pad {padding}: {what} differ by {d}");
        }
    }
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
        (ResNetConfig::resnet18(), [DeformableKernel::Composed, DeformableKernel::Burn]),
        (
            ResNetConfig::resnet50().with_base_width(16),
            [DeformableKernel::Composed, DeformableKernel::Composed],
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
