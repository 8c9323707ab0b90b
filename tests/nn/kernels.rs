//! The networks' own kernels (issue 15): the convolution with its own backward, the
//! decoder's ELU and reflection padding equal the burn paths they replace (values and
//! gradients, random shapes) and give the same bits on 1 and 2 threads.

use burn::module::Param;
use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::tensor::ops::PadMode;
use burn::tensor::{Device, Tensor, TensorData};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::nn::conv_kernel::conv2d;
use monodepth_repro::nn::elu_kernel::{composed, elu};
use monodepth_repro::nn::pad_kernel::reflect_pad;
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig { cases: 32, ..ProptestConfig::default() }
}

fn random(shape: [usize; 4], stream: &str, device: &Device) -> Tensor<4> {
    let values = uniform_vec(&mut rng(11, stream, 0), shape.iter().product(), -1.0, 1.0);
    Tensor::from_data(TensorData::new(values, shape), device)
}

fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().expect("f32")
}

fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// `max |a - b|` over `max(1, max |b|)`: both sums have at most a few hundred terms of size
/// about 1, so two summation orders differ by float rounding (~1e-6 of the scale).
fn scaled_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    let scale = b.iter().fold(1.0f32, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max((x - y).abs())) / scale
}

const TOLERANCE: f32 = 1e-5;

/// A convolution layer of the given geometry with random weights (and bias) on `device`.
#[derive(Debug, Clone, Copy)]
struct Layer {
    batch: usize,
    channels: [usize; 2],
    size: [usize; 2],
    kernel: [usize; 2],
    stride: [usize; 2],
    /// top, left, bottom, right
    padding: [usize; 4],
    dilation: [usize; 2],
    bias: bool,
}

impl Layer {
    fn module(&self, device: &Device) -> Conv2d {
        let [t, l, b, r] = self.padding;
        let mut conv = Conv2dConfig::new(self.channels, self.kernel)
            .with_stride(self.stride)
            .with_dilation(self.dilation)
            .with_padding(PaddingConfig2d::Explicit(t, l, b, r))
            .with_bias(self.bias)
            .init(device);
        let [cin, cout] = self.channels;
        let weight = random([cout, cin, self.kernel[0], self.kernel[1]], "weight", device);
        conv.weight = Param::from_tensor(weight);
        if self.bias {
            let values = uniform_vec(&mut rng(11, "bias", 0), cout, -1.0, 1.0);
            conv.bias = Some(Param::from_tensor(Tensor::from_floats(values.as_slice(), device)));
        }
        conv
    }

    fn fits(&self) -> bool {
        (0..2).all(|i| {
            let padded = self.size[i] + self.padding[i] + self.padding[i + 2];
            padded > self.dilation[i] * (self.kernel[i] - 1)
        })
    }

    /// Values, then the gradients of x, the weight and the bias (empty without one), of
    /// `ours` (the kernel) or burn's `Conv2d::forward`, under a random upstream gradient.
    fn run(&self, ours: bool) -> [Vec<f32>; 4] {
        let device = autodiff_device();
        let conv = self.module(&device);
        let [cin, _] = self.channels;
        let x = random([self.batch, cin, self.size[0], self.size[1]], "x", &device).require_grad();
        let y = if ours { conv2d(&conv, x.clone()) } else { conv.forward(x.clone()) };
        let probe = random(y.dims(), "probe", &device);
        let grads = (y.clone() * probe).sum().backward();
        let bias = conv.bias.as_ref().map_or(Vec::new(), |b| host(b.val().grad(&grads).unwrap()));
        [
            host(y.inner()),
            host(x.grad(&grads).expect("x grad")),
            host(conv.weight.val().grad(&grads).expect("weight grad")),
            bias,
        ]
    }
}

fn layers() -> impl Strategy<Value = Layer> {
    (
        (1usize..=3, 1usize..=5, 1usize..=6),
        (2usize..=11, 2usize..=11),
        (1usize..=3, 1usize..=3, 1usize..=2, 1usize..=2),
        (0usize..=2, 0usize..=2, 0usize..=2, 0usize..=2),
        (1usize..=2, 1usize..=2, any::<bool>()),
    )
        .prop_map(|((batch, cin, cout), (h, w), (kh, kw, sh, sw), padding, (dh, dw, bias))| Layer {
            batch,
            channels: [cin, cout],
            size: [h, w],
            kernel: [kh, kw],
            stride: [sh, sw],
            padding: [padding.0, padding.1, padding.2, padding.3],
            dilation: [dh, dw],
            bias,
        })
        .prop_filter("the kernel fits the padded input", Layer::fits)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_convolution_kernel_equals_burns_values_and_gradients(layer in layers()) {
        let ours = layer.run(true);
        let burns = layer.run(false);
        for (what, (a, b)) in ["values", "x grad", "weight grad", "bias grad"].iter().zip(ours.iter().zip(&burns)) {
            let d = scaled_diff(a, b);
            prop_assert!(d <= TOLERANCE, "{layer:?}: {what} differ by {d} of the scale");
        }
    }
}

/// The layers the networks use: ResNet's 7x7 stem (stride 2, padding 3), a 3x3 block and a
/// strided 1x1 shortcut, the decoder's valid 3x3 after reflection padding, the pose decoder's
/// 1x1 with bias; each on a small image; and a map large enough for one product per image
/// (at least 2048 output pixels and 16 output channels).
const NETWORK_LAYERS: [Layer; 6] = [
    square(2, [6, 8], [16, 20], 7, 2, 3, false),
    square(2, [8, 8], [8, 10], 3, 1, 1, false),
    square(2, [8, 16], [8, 10], 1, 2, 0, false),
    square(3, [5, 1], [10, 12], 3, 1, 0, true),
    square(2, [16, 12], [2, 7], 1, 1, 0, true),
    square(2, [3, 16], [48, 50], 3, 1, 1, true),
];

/// A layer with a square kernel, stride and padding on every side, and no dilation.
const fn square(
    batch: usize,
    channels: [usize; 2],
    size: [usize; 2],
    kernel: usize,
    stride: usize,
    padding: usize,
    bias: bool,
) -> Layer {
    Layer {
        batch,
        channels,
        size,
        kernel: [kernel; 2],
        stride: [stride; 2],
        padding: [padding; 4],
        dilation: [1, 1],
        bias,
    }
}

/// Layers proptest found a failure on (kept as cases of their own): a dilated tap whose every
/// column falls in the padding, its first input column past the end of the row.
const FOUND_LAYERS: [Layer; 1] = [Layer {
    batch: 1,
    channels: [1, 1],
    size: [3, 2],
    kernel: [1, 3],
    stride: [1, 1],
    padding: [0, 1, 0, 2],
    dilation: [1, 2],
    bias: false,
}];

#[test]
fn the_convolution_kernel_equals_burn_on_the_networks_layers() {
    for layer in NETWORK_LAYERS.into_iter().chain(FOUND_LAYERS) {
        let (ours, burns) = (layer.run(true), layer.run(false));
        for (what, (a, b)) in
            ["values", "x grad", "weight grad", "bias grad"].iter().zip(ours.iter().zip(&burns))
        {
            let d = scaled_diff(a, b);
            assert!(d <= TOLERANCE, "{layer:?}: {what} differ by {d} of the scale");
        }
    }
}

#[test]
fn same_padding_is_burns_at_every_stride_and_size() {
    let device = autodiff_device();
    for (size, stride, kernel) in
        [([9, 12], 2, 3), ([8, 7], 2, 3), ([5, 6], 1, 3), ([7, 9], 2, 1), ([6, 10], 3, 4)]
    {
        let conv = Conv2dConfig::new([3, 4], [kernel, kernel])
            .with_stride([stride, stride])
            .with_padding(PaddingConfig2d::Same)
            .init(&device);
        let run = |ours: bool| {
            let x = random([2, 3, size[0], size[1]], "x", &device).require_grad();
            let y = if ours { conv2d(&conv, x.clone()) } else { conv.forward(x.clone()) };
            let grads = (y.clone() * random(y.dims(), "probe", &device)).sum().backward();
            [
                host(y.inner()),
                host(x.grad(&grads).expect("x grad")),
                host(conv.weight.val().grad(&grads).unwrap()),
            ]
        };
        let (ours, burns) = (run(true), run(false));
        for (what, (a, b)) in
            ["values", "x grad", "weight grad"].iter().zip(ours.iter().zip(&burns))
        {
            let d = scaled_diff(a, b);
            assert!(
                d <= TOLERANCE,
                "{size:?} stride {stride} kernel {kernel}: {what} differ by {d}"
            );
        }
    }
}

#[test]
fn the_convolution_kernel_without_autodiff_gives_the_training_forward_values() {
    let layer = NETWORK_LAYERS[1];
    let device = default_device();
    let conv = layer.module(&device);
    let x = random([layer.batch, 8, 8, 10], "x", &device);
    let plain = host(conv2d(&conv, x));
    assert_eq!(bits(&plain), bits(&layer.run(true)[0]), "inference and training forward differ");
}

#[test]
fn grouped_and_dilated_same_padded_convolutions_are_burns_own() {
    let device = autodiff_device();
    let x = random([2, 4, 9, 9], "x", &device);
    let grouped = Conv2dConfig::new([4, 4], [3, 3]).with_groups(4).init(&device);
    let same = Conv2dConfig::new([4, 2], [3, 3])
        .with_padding(PaddingConfig2d::Same)
        .with_dilation([2, 2])
        .init(&device);
    for conv in [grouped, same] {
        assert_eq!(bits(&host(conv2d(&conv, x.clone()))), bits(&host(conv.forward(x.clone()))));
    }
}

fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool").install(f)
}

#[test]
fn the_convolution_kernel_gives_the_same_bits_on_one_and_two_threads() {
    let layer = square(3, [16, 24], [24, 40], 3, 1, 1, true);
    // The first is split over the batch, the second has one product per image.
    for layer in [layer, NETWORK_LAYERS[5]] {
        let run = |threads| on_threads(threads, || layer.run(true).map(|v| bits(&v)));
        assert_eq!(run(1), run(2), "{layer:?}: values or gradients differ between 1 and 2 threads");
    }
}

/// ELU's inputs: both branches, the boundary, and values whose `exp` overflows.
fn elu_inputs(device: &Device) -> Tensor<4> {
    let mut values = uniform_vec(&mut rng(11, "elu", 0), 2 * 3 * 5 * 7, -4.0, 4.0);
    values[..6].copy_from_slice(&[0.0, -0.0, 89.0, 200.0, -120.0, 1e-30]);
    Tensor::from_data(TensorData::new(values, [2, 3, 5, 7]), device)
}

#[test]
fn the_elu_op_gives_the_compositions_values_and_gradients_bit_for_bit() {
    let device = autodiff_device();
    let run = |op: bool| {
        let x = elu_inputs(&device).require_grad();
        let y = if op { elu(x.clone(), 1.0) } else { composed(x.clone(), 1.0).0 };
        let probe = random(y.dims(), "probe", &device);
        let grads = (y.clone() * probe).sum().backward();
        [host(y.inner()), host(x.grad(&grads).expect("x grad"))].map(|v| bits(&v))
    };
    assert_eq!(run(true), run(false));
    let grads = run(true)[1].iter().map(|&b| f32::from_bits(b)).collect::<Vec<_>>();
    assert!(grads.iter().all(|g| g.is_finite()), "a gradient is not finite");
}

#[test]
fn reflection_padding_equals_burns_values_and_gradients() {
    let device = autodiff_device();
    for (shape, pad) in [([2, 3, 5, 7], 1), ([1, 2, 4, 3], 2), ([1, 1, 2, 2], 1)] {
        let run = |ours: bool| {
            let x = random(shape, "x", &device).require_grad();
            let y = if ours {
                reflect_pad(x.clone(), pad)
            } else {
                x.clone().pad((pad, pad, pad, pad), PadMode::Reflect)
            };
            let probe = random(y.dims(), "probe", &device);
            let grads = (y.clone() * probe).sum().backward();
            [host(y.inner()), host(x.grad(&grads).expect("x grad"))]
        };
        let (ours, burns) = (run(true), run(false));
        assert_eq!(bits(&ours[0]), bits(&burns[0]), "{shape:?} pad {pad}: values");
        let d = scaled_diff(&ours[1], &burns[1]);
        assert!(d <= TOLERANCE, "{shape:?} pad {pad}: gradients differ by {d}");
    }
    let run = |threads| {
        on_threads(threads, || {
            let x = random([2, 8, 30, 41], "x", &device).require_grad();
            let y = reflect_pad(x.clone(), 1);
            let grads = (y.clone() * random(y.dims(), "probe", &device)).sum().backward();
            bits(&host(x.grad(&grads).expect("x grad")))
        })
    };
    assert_eq!(run(1), run(2), "the padding's gradient differs between 1 and 2 threads");
}
