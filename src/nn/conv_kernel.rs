//! A 2-D convolution whose backward is its own: the weight's gradient and the input's
//! gradient as matrix products (through the `gemm` crate burn itself uses), the input's
//! gradient folded back by col2im; the forward pass as matrix products of the batch's im2col
//! columns (one per image or one over the batch, `Split`), keeping the columns for the
//! backward pass.
//!
//! # Why
//! burn 0.22's autodiff computes a convolution's input gradient on flex as a transposed
//! convolution and its weight gradient as another convolution with the batch as channels;
//! together they take 3.3 times the forward pass (a 64-channel 3x3 layer at `[4, 64, 32,
//! 112]`: 13.6 ms forward, 44.5 ms backward on the development machine), where two matrix
//! products of the forward's size need about twice. `docs/notes.md` (2026-12-18, session 15,
//! "the networks' own kernels") has the measurements.
//!
//! # Determinism
//! The matrix products are gemm's, which splits the output between threads and sums every
//! element over k in one order whatever the thread count; every element of the input's
//! gradient is summed by one task in a fixed order (taps, then output pixels, ascending), the
//! bias gradient per channel in f64 in index order. The result does not depend on the thread
//! count (tested on 1 and 2).

use burn::nn::PaddingConfig2d;
use burn::nn::conv::Conv2d;
use burn::tensor::Tensor;
use burn_autodiff::NodeId;
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, NodeGuard, Ops};
use burn_flex::{Flex, FlexTensor};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::Arc;

use crate::kernel::{
    AdTensor, Placed, contiguous, f32_slice, flex_tensor, from_plain, place, record,
};

/// Shapes and options of one call (groups are always 1 here).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Geometry {
    batch: usize,
    channels: usize,
    height: usize,
    width: usize,
    channels_out: usize,
    kernel: [usize; 2],
    stride: [usize; 2],
    /// `(before, after)` per spatial dimension (rows, columns).
    padding: [(usize, usize); 2],
    dilation: [usize; 2],
    out: [usize; 2],
}

impl Geometry {
    /// The geometry of `weight [C_out, C, kh, kw]` on `x [B, C, H, W]`, or `None` when the
    /// kernel (dilated) does not fit the padded input.
    fn new(
        x: [usize; 4],
        weight: [usize; 4],
        stride: [usize; 2],
        padding: [(usize, usize); 2],
        dilation: [usize; 2],
    ) -> Option<Geometry> {
        let [batch, channels, height, width] = x;
        let [channels_out, _, kh, kw] = weight;
        let size = |n: usize, k: usize, i: usize| {
            let padded = n + padding[i].0 + padding[i].1;
            let span = dilation[i] * (k - 1) + 1;
            (padded >= span && stride[i] > 0).then(|| (padded - span) / stride[i] + 1)
        };
        Some(Geometry {
            batch,
            channels,
            height,
            width,
            channels_out,
            kernel: [kh, kw],
            stride,
            padding,
            dilation,
            out: [size(height, kh, 0)?, size(width, kw, 1)?],
        })
    }

    fn taps(&self) -> usize {
        self.kernel[0] * self.kernel[1]
    }

    fn rows(&self) -> usize {
        self.channels * self.taps()
    }

    fn pixels_out(&self) -> usize {
        self.out[0] * self.out[1]
    }

    fn pixels_in(&self) -> usize {
        self.height * self.width
    }
}

/// The output indices `o` in `0..out` whose input position `o s + k d - pad` along
/// dimension `i` lies inside the input, and that position's value at the first of them.
fn valid_range(g: &Geometry, i: usize, k: usize) -> (Range<usize>, usize) {
    let (stride, size) = (g.stride[i], if i == 0 { g.height } else { g.width });
    let offset = (k * g.dilation[i]) as isize - g.padding[i].0 as isize;
    let first = if offset >= 0 { 0 } else { (-offset) as usize }.div_ceil(stride);
    let end = ((size as isize - offset).max(0) as usize).div_ceil(stride).min(g.out[i]);
    let first = first.min(end);
    (first..end, (first as isize * stride as isize + offset).max(0) as usize)
}

/// The output rows and columns that tap `tap` of the kernel reads inside the input, with the
/// input row and column of the first of each; `None` when every column of the tap is padding
/// (its first input column may then lie past the end of the row).
fn tap_window(g: &Geometry, tap: usize) -> Option<(Range<usize>, usize, Range<usize>, usize)> {
    let (rows, first_row) = valid_range(g, 0, tap / g.kernel[1]);
    let (cols, first_col) = valid_range(g, 1, tap % g.kernel[1]);
    (!cols.is_empty()).then_some((rows, first_row, cols, first_col))
}

/// Row `(c, tap)` of the columns of one image, from its channel plane `[H, W]`: the input at
/// tap `(i, j)` of every output pixel, into `dst` (`H_out W_out` values, zeros left where the
/// tap falls in the padding).
fn fill_row(g: &Geometry, tap: usize, plane: &[f32], dst: &mut [f32]) {
    let Some((rows, first_row, cols, first_col)) = tap_window(g, tap) else { return };
    for (n, oy) in rows.enumerate() {
        let iy = first_row + n * g.stride[0];
        let line = &plane[iy * g.width..(iy + 1) * g.width];
        let dst = &mut dst[oy * g.out[1]..(oy + 1) * g.out[1]][cols.clone()];
        if g.stride[1] == 1 {
            dst.copy_from_slice(&line[first_col..first_col + dst.len()]);
        } else {
            for (n, value) in dst.iter_mut().enumerate() {
                *value = line[first_col + n * g.stride[1]];
            }
        }
    }
}

/// Adds row `(c, tap)` of one image's columns gradient (`src`, `H_out W_out` values) onto its
/// channel plane's gradient, output pixels in ascending order.
fn fold_row(g: &Geometry, tap: usize, src: &[f32], plane: &mut [f32]) {
    let Some((rows, first_row, cols, first_col)) = tap_window(g, tap) else { return };
    for (n, oy) in rows.enumerate() {
        let iy = first_row + n * g.stride[0];
        let line = &mut plane[iy * g.width..(iy + 1) * g.width];
        let src = &src[oy * g.out[1]..(oy + 1) * g.out[1]][cols.clone()];
        if g.stride[1] == 1 {
            for (total, &value) in line[first_col..first_col + src.len()].iter_mut().zip(src) {
                *total += value;
            }
        } else {
            for (n, &value) in src.iter().enumerate() {
                line[first_col + n * g.stride[1]] += value;
            }
        }
    }
}

/// The columns of the batch, `[C kh kw, B H_out W_out]`: row `(c, i, j)` holds, image after
/// image, the input at tap `(i, j)` of every output pixel (0 in the padding).
fn columns(g: &Geometry, x: &[f32]) -> Vec<f32> {
    let (taps, pixels, width) = (g.taps(), g.pixels_out(), g.batch * g.pixels_out());
    let image_in = g.channels * g.pixels_in();
    let mut out = vec![0.0f32; g.rows() * width];
    out.par_chunks_mut(width).enumerate().for_each(|(row, dst)| {
        let (c, tap) = (row / taps, row % taps);
        for (b, segment) in dst.chunks_mut(pixels).enumerate() {
            let plane = &x[b * image_in + c * g.pixels_in()..][..g.pixels_in()];
            fill_row(g, tap, plane, segment);
        }
    });
    out
}

/// Folds the columns gradient back onto the input's gradient `[B, C, H, W]`, with `row(b, r)`
/// the `H_out W_out` values of row `r = (c, i, j)` of image `b`: each input element sums its
/// taps in order `(i, j)`, then output pixels; every channel plane is one task.
fn fold_columns<'a>(g: &Geometry, row: impl Fn(usize, usize) -> &'a [f32] + Sync) -> Vec<f32> {
    let taps = g.taps();
    let mut out = vec![0.0f32; g.batch * g.channels * g.pixels_in()];
    out.par_chunks_mut(g.pixels_in()).enumerate().for_each(|(index, plane)| {
        let (b, c) = (index / g.channels, index % g.channels);
        for tap in 0..taps {
            fold_row(g, tap, row(b, c * taps + tap), plane);
        }
    });
    out
}

/// `[B, C, P]` as `[C, B P]` (`to_batch_major` false) or back (true).
fn swap_batch(values: &[f32], [b, c, p]: [usize; 3], to_batch_major: bool) -> Vec<f32> {
    let mut out = vec![0.0f32; values.len()];
    if to_batch_major {
        out.par_chunks_mut(p).enumerate().for_each(|(row, dst)| {
            let (image, channel) = (row / c, row % c);
            dst.copy_from_slice(&values[channel * b * p + image * p..][..p]);
        });
    } else {
        out.par_chunks_mut(b * p).enumerate().for_each(|(channel, dst)| {
            for (image, segment) in dst.chunks_mut(p).enumerate() {
                segment.copy_from_slice(&values[(image * c + channel) * p..][..p]);
            }
        });
    }
    out
}

/// `lhs [m, k] x rhs [k, n]` as a new row-major `[m, n]`, each operand given by its row and
/// column strides (in elements). With `Rayon`, gemm splits the output between threads and
/// sums every element over k in the same order whatever the thread count.
fn matmul(
    (m, n, k): (usize, usize, usize),
    lhs: &[f32],
    (lhs_rs, lhs_cs): (usize, usize),
    rhs: &[f32],
    (rhs_rs, rhs_cs): (usize, usize),
    parallelism: gemm::Parallelism,
) -> Vec<f32> {
    if m == 0 || n == 0 || k == 0 {
        return vec![0.0; m * n];
    }
    let last = |rs: usize, cs: usize, rows: usize, cols: usize| (rows - 1) * rs + (cols - 1) * cs;
    assert!(last(lhs_rs, lhs_cs, m, k) < lhs.len(), "conv_kernel::matmul: lhs out of bounds");
    assert!(last(rhs_rs, rhs_cs, k, n) < rhs.len(), "conv_kernel::matmul: rhs out of bounds");
    let mut dst: Vec<f32> = Vec::with_capacity(m * n);
    // SAFETY: the asserts above keep every element gemm reads inside `lhs` and `rhs`; `dst`
    // has capacity for m x n elements in row-major order (row stride n, column stride 1).
    // With read_dst false and k > 0, gemm writes every one of them without reading it, so
    // all m x n are initialised when the length is set.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.spare_capacity_mut().as_mut_ptr().cast::<f32>(),
            1,
            n as isize,
            false,
            lhs.as_ptr(),
            lhs_cs as isize,
            lhs_rs as isize,
            rhs.as_ptr(),
            rhs_cs as isize,
            rhs_rs as isize,
            0.0,
            1.0,
            false,
            false,
            false,
            parallelism,
        );
        dst.set_len(m * n);
    }
    dst
}

/// How a layer's matrix products are split between threads: one product per image (each on
/// one thread) for large maps with many channels, one product over the whole batch (gemm
/// splitting it) otherwise. Measured on the development machine (2026-12-18, `docs/notes.md`):
/// per image is faster for `[4, 64, 32, 112]`, the batch for small maps, where a product per
/// image has too few columns, and for one or two output channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Split {
    Images,
    Batch,
}

impl Geometry {
    fn split(&self) -> Split {
        if self.batch >= 2 && self.pixels_out() >= 2048 && self.channels_out >= 16 {
            Split::Images
        } else {
            Split::Batch
        }
    }
}

/// The output `[B, C_out, H_out, W_out]` of the input `[B, C, H, W]`, the weight
/// `[C_out, C, kh, kw]` and the bias, as `W [C_out, C kh kw] x columns` (per image or over
/// the batch, [`Split`]), and the columns (for the backward pass).
fn forward_values(
    g: &Geometry,
    x: &[f32],
    weight: &[f32],
    bias: Option<&[f32]>,
) -> (Vec<f32>, Vec<f32>) {
    let (rows, pixels, cout) = (g.rows(), g.pixels_out(), g.channels_out);
    let width = g.batch * pixels;
    let cols = columns(g, x);
    let add_bias = |out: &mut [f32], stride: usize| {
        if let Some(bias) = bias {
            for (row, &value) in out.chunks_mut(stride).zip(bias) {
                row.iter_mut().for_each(|v| *v += value);
            }
        }
    };
    let out = match g.split() {
        Split::Images => {
            let per_image: Vec<Vec<f32>> = (0..g.batch)
                .into_par_iter()
                .map(|b| {
                    let rhs = &cols[b * pixels..];
                    let mut out =
                        matmul((cout, pixels, rows), weight, (rows, 1), rhs, (width, 1), SINGLE);
                    add_bias(&mut out, pixels);
                    out
                })
                .collect();
            per_image.concat()
        }
        Split::Batch => {
            let mut out = matmul((cout, width, rows), weight, (rows, 1), &cols, (width, 1), SHARED);
            add_bias(&mut out, width);
            swap_batch(&out, [g.batch, cout, pixels], true)
        }
    };
    (out, cols)
}

const SINGLE: gemm::Parallelism = gemm::Parallelism::None;
const SHARED: gemm::Parallelism = gemm::Parallelism::Rayon(0);

/// The gradients of the input `[B, C, H, W]`, the weight `[C_out, C, kh, kw]` and the bias
/// `[C_out]`, all contiguous row-major, from the output's gradient `[B, C_out, H_out, W_out]`
/// and the forward pass's columns `cols`.
fn backward_values(
    g: &Geometry,
    cols: &[f32],
    weight: &[f32],
    grad: &[f32],
) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let (rows, pixels, cout) = (g.rows(), g.pixels_out(), g.channels_out);
    let width = g.batch * pixels;
    let bias_grad = (0..cout)
        .into_par_iter()
        .map(|o| {
            let per_image = (0..g.batch).map(|b| &grad[(b * cout + o) * pixels..][..pixels]);
            per_image.flatten().map(|&v| f64::from(v)).sum::<f64>() as f32
        })
        .collect();
    let (x_grad, weight_grad) = match g.split() {
        Split::Images => {
            let per_image: Vec<(Vec<f32>, Vec<f32>)> = (0..g.batch)
                .into_par_iter()
                .map(|b| {
                    let (grad_b, cols_b) = (&grad[b * cout * pixels..], &cols[b * pixels..]);
                    // dW_b [C_out, rows] = dY_b [C_out, P] x cols_b^T [P, rows]
                    let weight_grad = matmul(
                        (cout, rows, pixels),
                        grad_b,
                        (pixels, 1),
                        cols_b,
                        (1, width),
                        SINGLE,
                    );
                    // dcols_b [rows, P] = W^T [rows, C_out] x dY_b [C_out, P]
                    let grad_cols = matmul(
                        (rows, pixels, cout),
                        weight,
                        (1, rows),
                        grad_b,
                        (pixels, 1),
                        SINGLE,
                    );
                    (grad_cols, weight_grad)
                })
                .collect();
            let x_grad = fold_columns(g, |b, r| &per_image[b].0[r * pixels..][..pixels]);
            let mut weight_grad = vec![0.0f32; cout * rows];
            for (_, part) in &per_image {
                for (total, value) in weight_grad.iter_mut().zip(part) {
                    *total += value;
                }
            }
            (x_grad, weight_grad)
        }
        Split::Batch => {
            let grad = swap_batch(grad, [g.batch, cout, pixels], false);
            // dW [C_out, rows] = dY [C_out, B P] x cols^T [B P, rows]
            let weight_grad =
                matmul((cout, rows, width), &grad, (width, 1), cols, (1, width), SHARED);
            // dcols [rows, B P] = W^T [rows, C_out] x dY [C_out, B P]
            let grad_cols =
                matmul((rows, width, cout), weight, (1, rows), &grad, (width, 1), SHARED);
            let x_grad = fold_columns(g, |b, r| &grad_cols[r * width + b * pixels..][..pixels]);
            (x_grad, weight_grad)
        }
    };
    (x_grad, weight_grad, bias_grad)
}

/// The forward pass on flex tensors, and the columns.
fn forward(
    g: &Geometry,
    x: &FlexTensor,
    weight: &FlexTensor,
    bias: Option<&FlexTensor>,
) -> (FlexTensor, Vec<f32>) {
    let (x, weight, bias) = (contiguous(x), contiguous(weight), bias.map(contiguous));
    let (out, cols) =
        forward_values(g, f32_slice(&x), f32_slice(&weight), bias.as_ref().map(f32_slice));
    (flex_tensor(out, vec![g.batch, g.channels_out, g.out[0], g.out[1]]), cols)
}

#[derive(Debug, Clone)]
struct ConvState {
    weight: NodeId,
    /// The batch's columns from the forward pass (all the backward needs of x).
    columns: Arc<Vec<f32>>,
    geometry: Geometry,
}

/// The gradients of x, the weight and the bias, in the parents' order.
fn gradients(
    state: ConvState,
    grad: FlexTensor,
    checkpointer: &mut Checkpointer,
) -> [FlexTensor; 3] {
    let g = state.geometry;
    let weight = contiguous(&checkpointer.retrieve_node_output::<FlexTensor>(state.weight));
    let grad = contiguous(&grad);
    let (x_grad, weight_grad, bias_grad) =
        backward_values(&g, &state.columns, f32_slice(&weight), f32_slice(&grad));
    [
        flex_tensor(x_grad, vec![g.batch, g.channels, g.height, g.width]),
        flex_tensor(weight_grad, vec![g.channels_out, g.channels, g.kernel[0], g.kernel[1]]),
        flex_tensor(bias_grad, vec![g.channels_out]),
    ]
}

/// The op with a bias (`N = 3`: x, weight, bias) or without (`N = 2`).
#[derive(Debug)]
struct ConvBackward<const N: usize>;

impl<const N: usize> Backward<Flex, N> for ConvBackward<N> {
    type State = ConvState;

    fn backward(
        self,
        ops: Ops<Self::State, N>,
        grads: &mut Gradients,
        checkpointer: &mut Checkpointer,
    ) {
        let grad = grads.consume::<Flex>(&ops.node);
        let computed = gradients(ops.state, grad, checkpointer);
        for (parent, value) in ops.parents.iter().zip(computed) {
            if let Some(node) = parent {
                grads.register::<Flex>(node.id, value);
            }
        }
    }
}

/// The convolution on autodiff tensors, recorded as one op with `N` parents (x, weight and,
/// for `N = 3`, the bias).
fn tracked<const N: usize>(
    g: Geometry,
    x: &AdTensor,
    weight: &AdTensor,
    bias: Option<&AdTensor>,
    nodes: [NodeGuard; N],
) -> Tensor<4> {
    let bias_value = bias.map(|b| b.primitive());
    record(
        ConvBackward::<N>,
        nodes,
        || forward(&g, x.primitive(), weight.primitive(), bias_value),
        |checkpoint, columns| ConvState {
            weight: checkpoint(weight),
            columns: Arc::new(columns),
            geometry: g,
        },
    )
}

/// burn's `Same` padding of one dimension: the output has `ceil(n / stride)` elements, the
/// padding they need is split with the smaller half first (burn-nn's `padding.rs`; it does
/// not count a dilation, so dilated `Same` convolutions stay burn's own).
fn same_padding(n: usize, kernel: usize, stride: usize) -> (usize, usize) {
    let out = n.div_ceil(stride);
    let total = if out > 0 { ((out - 1) * stride + kernel).saturating_sub(n) } else { 0 };
    (total / 2, total - total / 2)
}

/// `conv`'s convolution of `x`, computed as one matrix product per image, with its own
/// backward on flex autodiff.
///
/// # Formula
/// ```text
/// y[b,o,p] = bias[o] + sum_{c,i,j} w[o,c,i,j] x[b, c, p_y s_0 - pad_top + i d_0,
///                                               p_x s_1 - pad_left + j d_1]   (0 outside)
/// y_b = W cols_b,   dx_b = col2im(W^T dy_b),   dW = sum_b dy_b cols_b^T,   dbias = sum dy
/// ```
/// with `cols_b [C kh kw, H_out W_out]` the image's columns, kept from the forward pass for
/// the backward one.
///
/// # Shapes
/// `[B, C_in, H, W] -> [B, C_out, H_out, W_out]`, as [`Conv2d::forward`].
///
/// # Panics
/// As [`Conv2d::forward`] (channel mismatch, a kernel larger than the padded input).
///
/// # Reference
/// torch `nn.Conv2d`; burn [`Conv2d::forward`].
///
/// # Difference
/// The sums run in another order than burn's kernels: values and gradients agree to float
/// rounding (tested against burn's on random shapes with strides, padding and dilation).
/// Grouped convolutions, dilated `Same` padding, a kernel that does not fit and tensors off flex
/// (the `ndarray` feature) take [`Conv2d::forward`] itself.
pub fn conv2d(conv: &Conv2d, x: Tensor<4>) -> Tensor<4> {
    let padding = match conv.padding {
        PaddingConfig2d::Valid => Some([(0, 0), (0, 0)]),
        PaddingConfig2d::Explicit(top, left, bottom, right) => Some([(top, bottom), (left, right)]),
        PaddingConfig2d::Same if conv.dilation == [1, 1] => {
            let [_, _, h, w] = x.dims();
            Some([
                same_padding(h, conv.kernel_size[0], conv.stride[0]),
                same_padding(w, conv.kernel_size[1], conv.stride[1]),
            ])
        }
        PaddingConfig2d::Same => None,
    };
    let weight = conv.weight.val();
    let geometry =
        padding.filter(|_| conv.groups == 1 && x.dims()[1] == weight.dims()[1]).and_then(
            |padding| Geometry::new(x.dims(), weight.dims(), conv.stride, padding, conv.dilation),
        );
    let Some(g) = geometry else {
        return conv.forward(x);
    };
    let bias = conv.bias.as_ref().map(|b| b.val());
    match (place(&x), place(&weight), bias.as_ref().map(place)) {
        (Placed::Tracked(tx), Placed::Tracked(tw), None) => {
            tracked(g, &tx, &tw, None, [tx.node(), tw.node()])
        }
        (Placed::Tracked(tx), Placed::Tracked(tw), Some(Placed::Tracked(tb))) => {
            tracked(g, &tx, &tw, Some(&tb), [tx.node(), tw.node(), tb.node()])
        }
        (Placed::Plain(px), Placed::Plain(pw), None) => from_plain(forward(&g, &px, &pw, None).0),
        (Placed::Plain(px), Placed::Plain(pw), Some(Placed::Plain(pb))) => {
            from_plain(forward(&g, &px, &pw, Some(&pb)).0)
        }
        _ => conv.forward(x),
    }
}
