//! Decoder heads, pose net (with brightness) and motion net: shapes and start values.

use burn::module::Param;
use burn::tensor::{Tensor, TensorData};
use monodepth_repro::backend::default_device;
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::nn::motion::auto_mask_residual;
use monodepth_repro::nn::{
    BrightnessHead, DepthDecoderConfig, DepthHead, EncoderKind, MotionNetConfig, PoseNetConfig,
    UncertaintyChannel, motion::ResidualMask,
};

fn images(seed_index: u64, shape: [usize; 4]) -> Tensor<4> {
    let n = shape.iter().product();
    let values = uniform_vec(&mut rng(9, "heads", seed_index), n, 0.0, 1.0);
    Tensor::from_data(TensorData::new(values, shape), &default_device())
}

fn min_max(t: &Tensor<4>) -> (f32, f32) {
    let flat = t.clone().flatten::<1>(0, 3);
    (flat.clone().min().into_scalar::<f32>(), flat.max().into_scalar::<f32>())
}

#[test]
fn decoder_heads_and_uncertainty_channel() {
    let device = default_device();
    let encoder = EncoderKind::ResNet18.init(&device);
    let features = encoder.forward(images(0, [2, 3, 64, 96])).unwrap();
    let sigmoid = DepthDecoderConfig::new(encoder.num_ch_enc(), DepthHead::Sigmoid)
        .with_uncertainty(UncertaintyChannel::Sigmoid)
        .init(&device);
    let out = sigmoid.forward(&features).unwrap();
    let uncertainty = out.uncertainty.expect("configured");
    for (s, (depth, sigma)) in out.depth.iter().zip(&uncertainty).enumerate() {
        assert_eq!(depth.dims(), [2, 1, 64 >> s, 96 >> s]);
        assert_eq!(sigma.dims(), [2, 1, 64 >> s, 96 >> s]);
        for t in [depth, sigma] {
            let (lo, hi) = min_max(t);
            assert!(lo > 0.0 && hi < 1.0, "sigmoid output in (0, 1), got [{lo}, {hi}]");
        }
    }
    // The raw head can leave (0, 1): with the same weights it is the sigmoid's logit.
    let mut raw = DepthDecoderConfig::new(encoder.num_ch_enc(), DepthHead::Raw).init(&device);
    let plain = DepthDecoderConfig::new(encoder.num_ch_enc(), DepthHead::Sigmoid).init(&device);
    raw.upconv_0 = plain.upconv_0.clone();
    raw.upconv_1 = plain.upconv_1.clone();
    raw.dispconv = plain.dispconv.clone();
    let logits = raw.forward(&features).unwrap();
    assert!(logits.uncertainty.is_none());
    let sig = plain.forward(&features).unwrap();
    let diff = (burn::tensor::activation::sigmoid(logits.depth[0].clone()) - sig.depth[0].clone())
        .abs()
        .flatten::<1>(0, 3)
        .max()
        .into_scalar::<f32>();
    assert!(diff < 1e-6, "sigmoid(raw) == sigmoid head, diff {diff}");
}

#[test]
fn a_sigmoid_start_sets_the_depth_channels_bias_and_keeps_the_uncertaintys() {
    let device = default_device();
    let encoder = EncoderKind::ResNet18.init(&device);
    let features = encoder.forward(images(0, [1, 3, 64, 64])).unwrap();
    let seeded = DepthDecoderConfig::new(encoder.num_ch_enc(), DepthHead::Sigmoid)
        .with_uncertainty(UncertaintyChannel::Sigmoid)
        .init(&device);
    let mut started = seeded.clone().with_sigmoid_start(0.1);
    let bias = |c: &burn::nn::conv::Conv2d| {
        c.bias.as_ref().unwrap().val().into_data().try_into_vec::<f32>().unwrap()
    };
    for (before, after) in seeded.dispconv.iter().zip(&started.dispconv) {
        let (before, after) = (bias(before), bias(after));
        assert!((after[0] - (0.1f32 / 0.9).ln()).abs() < 1e-6, "logit(0.1), found {}", after[0]);
        assert_eq!(after[1], before[1], "the uncertainty channel keeps its bias");
    }
    // Where the weights add nothing, the head outputs the start exactly.
    for conv in &mut started.dispconv {
        conv.weight = Param::from_tensor(conv.weight.val().zeros_like());
    }
    for depth in started.forward(&features).unwrap().depth {
        let (lo, hi) = min_max(&depth);
        assert!((lo - 0.1).abs() < 1e-6 && (hi - 0.1).abs() < 1e-6, "[{lo}, {hi}]");
    }
}

#[test]
fn pose_net_shapes_and_brightness_starts_at_identity() {
    let device = default_device();
    let pose = PoseNetConfig::new(BrightnessHead::Affine).init(&device);
    let out = pose.forward(images(1, [2, 3, 64, 64]), images(2, [2, 3, 64, 64])).unwrap();
    assert_eq!(out.axis_angle.dims(), [2, 3]);
    assert_eq!(out.translation.dims(), [2, 3]);
    let brightness = out.brightness.expect("configured");
    // Exactly a = 1, b = 0 at initialisation (zero-initialised last layer).
    assert_eq!(brightness.a.into_data().try_into_vec::<f32>().unwrap(), vec![1.0, 1.0]);
    assert_eq!(brightness.b.into_data().try_into_vec::<f32>().unwrap(), vec![0.0, 0.0]);
    // The 0.01 scaling keeps the initial pose small.
    let max = out.translation.abs().max().into_scalar::<f32>();
    assert!(max < 0.05, "initial translation {max}");
    let plain = PoseNetConfig::default().init(&device);
    let out = plain.forward(images(1, [1, 3, 64, 64]), images(2, [1, 3, 64, 64])).unwrap();
    assert!(out.brightness.is_none());
    let err = plain.forward(images(1, [1, 3, 64, 64]), images(2, [1, 3, 64, 96])).unwrap_err();
    assert!(err.to_string().contains("differ in shape"), "{err}");
}

#[test]
fn the_translation_factor_and_the_brightness_scale_act_on_their_outputs_only() {
    use monodepth_repro::nn::init::SeededInit;
    let device = default_device();
    let net = |translation: f64, brightness: f64| {
        let mut pose = PoseNetConfig::new(BrightnessHead::Affine)
            .with_translation_scale(translation)
            .with_brightness_scale(brightness)
            .init(&device)
            .init_seeded(5, "pose");
        // A non-zero brightness head, so that its scale shows.
        let head = pose.decoder.brightness.as_mut().unwrap();
        head.weight = Param::from_tensor(head.weight.val().ones_like().mul_scalar(0.01));
        pose.forward(images(1, [2, 3, 64, 64]), images(2, [2, 3, 64, 64])).unwrap()
    };
    let host = |t: Tensor<2>| t.into_data().try_into_vec::<f32>().unwrap();
    let (unit, scaled) = (net(1.0, 0.01), net(3.0, 0.1));
    let (t1, t3) = (host(unit.translation), host(scaled.translation));
    assert!(t1.iter().all(|t| t.abs() > 1e-7), "a translation to scale: {t1:?}");
    for (x, y) in t1.iter().zip(&t3) {
        assert!((3.0 * x - y).abs() <= 1e-6 * y.abs().max(1e-6), "{y} is not 3 x {x}");
    }
    assert_eq!(host(unit.axis_angle), host(scaled.axis_angle), "rotations are not scaled");
    let (b1, b10) = (unit.brightness.unwrap(), scaled.brightness.unwrap());
    for (x, y) in host(b1.a.clone()).iter().zip(host(b10.a.clone())) {
        // ln a = s x: ten times the scale, ten times the log gain.
        assert!((10.0 * x.ln() - y.ln()).abs() <= 1e-4 * y.ln().abs(), "a {y} vs {x}");
        assert!(x.ln().abs() > 1e-6, "a gain to scale: {x}");
    }
    for (x, y) in host(b1.b).iter().zip(host(b10.b)) {
        assert!((10.0 * x - y).abs() <= 1e-5 * y.abs().max(1e-6), "b {y} vs {x}");
        assert!(x.abs() > 1e-7, "a bias to scale: {x}");
    }
}

#[test]
fn motion_net_gives_full_resolution_residual_and_clamped_scales() {
    let device = default_device();
    let mut net = MotionNetConfig { residual_mask: ResidualMask::Unmasked, ..Default::default() }
        .init(&device);
    let (rgb1, rgb2) = (images(3, [2, 3, 64, 96]), images(4, [2, 3, 64, 96]));
    let (d1, d2) = (images(5, [2, 1, 64, 96]), images(6, [2, 1, 64, 96]));
    let out = net.forward(rgb1.clone(), d1.clone(), rgb2.clone(), d2.clone()).unwrap();
    assert_eq!(out.rotation.dims(), [2, 3]);
    assert_eq!(out.background_translation.dims(), [2, 3]);
    assert_eq!(out.residual_translation.dims(), [2, 3, 64, 96]);
    // A scale driven below the bound acts as 0.001: outputs scale by 0.001 / 0.01.
    net.translation_scale = Param::from_tensor(Tensor::from_floats([-1.0], &device));
    let clamped = net.forward(rgb1, d1, rgb2, d2.clone()).unwrap();
    let ratio = (clamped.residual_translation / out.residual_translation.clone())
        .flatten::<1>(0, 3)
        .mean()
        .into_scalar::<f32>();
    assert!((ratio - 0.1).abs() < 1e-4, "ratio {ratio}");
    let err = net.forward(
        images(3, [2, 3, 64, 96]),
        d2,
        images(4, [2, 3, 64, 96]),
        images(7, [2, 1, 64, 64]),
    );
    assert!(err.unwrap_err().to_string().contains("motion net depth2"));
}

#[test]
fn auto_mask_keeps_exactly_the_pixels_above_the_mean_norm() {
    // Two pixels with norms 1 and 3: mean 2, only the second survives.
    let device = default_device();
    let t = Tensor::<4>::from_data(
        TensorData::new(vec![1.0f32, 3.0, 0.0, 0.0, 0.0, 0.0], [1, 3, 1, 2]),
        &device,
    );
    let masked = auto_mask_residual(t).into_data().try_into_vec::<f32>().unwrap();
    assert_eq!(masked, vec![0.0, 3.0, 0.0, 0.0, 0.0, 0.0]);
}

#[test]
fn the_decoders_elu_matches_burns_forward_and_keeps_a_finite_gradient_above_88() {
    use monodepth_repro::backend::autodiff_device;
    use monodepth_repro::nn::decoder::elu;
    let inputs = [-120.0f32, -20.0, -1.5, -1e-3, 0.0, 1e-3, 0.7, 50.0, 88.0, 89.0, 200.0];
    let row = |device: &burn::tensor::Device| {
        Tensor::<4>::from_data(TensorData::new(inputs.to_vec(), [1, 1, 1, inputs.len()]), device)
    };
    let host = default_device();
    let ours: Vec<f32> = elu(row(&host), 1.0).into_data().try_to_vec::<f32>().unwrap();
    let burns: Vec<f32> =
        burn::tensor::activation::elu(row(&host), 1.0).into_data().try_to_vec::<f32>().unwrap();
    assert_eq!(
        ours.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        burns.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    let device = autodiff_device();
    let x = row(&device).require_grad();
    let grads = elu(x.clone(), 1.0).sum().backward();
    let g: Vec<f32> = x.grad(&grads).unwrap().into_data().try_to_vec::<f32>().unwrap();
    for (&input, &grad) in inputs.iter().zip(&g) {
        let expected = if input > 0.0 { 1.0 } else { input.exp() };
        assert_eq!(grad, expected, "d elu / dx at {input}");
    }
}
