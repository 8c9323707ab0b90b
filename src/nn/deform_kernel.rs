//! A deformable convolution (no modulation) with a hand-written backward: the default kernel
//! of the deformable ResNets.
//!
//! # Why
//! On flex, burn's `deform_conv2d` backward is a scalar single-threaded loop, and the
//! `grid_sample_2d` composition ([`super::deformable::deform_conv2d_composed`]) runs through
//! autodiff as a chain of per-channel gathers, scatters and masks on `[B, C, 9 H, W]`. Both
//! recompute the same bilinear corners for every channel. Here the four corners and weights
//! of every (batch, tap, output pixel) are computed once and shared by all channels; the
//! gather, its scatter-add (gradient of the input) and the offset gradient are plain loops,
//! and the contractions with the weight are batched matmuls.
//!
//! # Determinism
//! Every output element is written by exactly one rayon task, which sums in a fixed order
//! (channels, taps, pixels ascending), so results do not depend on the thread count.

use burn::tensor::{Device, Tensor, TensorData};
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops};
use burn_flex::{Flex, FlexTensor};
use rayon::prelude::*;

use crate::kernel::{AdTensor, Placed, from_plain, place, record, to_plain};

use super::deformable::{check_shapes, deform_conv2d_composed};

/// Shapes and convolution options of one call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Geometry {
    batch: usize,
    channels: usize,
    height: usize,
    width: usize,
    channels_out: usize,
    kernel: [usize; 2],
    out: [usize; 2],
    stride: [usize; 2],
    padding: [usize; 2],
    dilation: [usize; 2],
}

impl Geometry {
    fn taps(&self) -> usize {
        self.kernel[0] * self.kernel[1]
    }

    fn pixels_out(&self) -> usize {
        self.out[0] * self.out[1]
    }
}

/// The four bilinear corners `(y0,x0), (y0,x1), (y1,x0), (y1,x1)` of every `(b, k, p)`:
/// flat input index, weight, and the weight's derivatives by the row and column position.
/// A corner outside the image has weight and derivatives 0 (zero padding).
struct Corners {
    index: Vec<[u32; 4]>,
    weight: Vec<[f32; 4]>,
    d_row: Vec<[f32; 4]>,
    d_col: Vec<[f32; 4]>,
}

fn corners(g: &Geometry, offset: &[f32]) -> Corners {
    let (taps, pixels) = (g.taps(), g.pixels_out());
    let n = g.batch * taps * pixels;
    let mut index = vec![[0u32; 4]; n];
    let mut weight = vec![[0f32; 4]; n];
    let mut d_row = vec![[0f32; 4]; n];
    let mut d_col = vec![[0f32; 4]; n];
    index
        .par_chunks_mut(pixels)
        .zip(weight.par_chunks_mut(pixels))
        .zip(d_row.par_chunks_mut(pixels).zip(d_col.par_chunks_mut(pixels)))
        .enumerate()
        .for_each(|(bk, ((index, weight), (d_row, d_col)))| {
            let (b, k) = (bk / taps, bk % taps);
            let (i, j) = (k / g.kernel[1], k % g.kernel[1]);
            let rows = &offset[(b * 2 * taps + 2 * k) * pixels..][..pixels];
            let cols = &offset[(b * 2 * taps + 2 * k + 1) * pixels..][..pixels];
            for p in 0..pixels {
                let (oy, ox) = (p / g.out[1], p % g.out[1]);
                let base_y = (oy * g.stride[0] + i * g.dilation[0]) as f32 - g.padding[0] as f32;
                let base_x = (ox * g.stride[1] + j * g.dilation[1]) as f32 - g.padding[1] as f32;
                let (y, x) = (base_y + rows[p], base_x + cols[p]);
                if !(y.is_finite() && x.is_finite()) {
                    // A non-finite offset poisons the sample (and its gradients), as burn's
                    // kernel does, so the divergence guard sees it instead of a silent zero.
                    weight[p] = [f32::NAN; 4];
                    d_row[p] = [f32::NAN; 4];
                    d_col[p] = [f32::NAN; 4];
                    continue;
                }
                let (y0, x0) = (y.floor(), x.floor());
                let (ly, lx) = (y - y0, x - x0);
                let (hy, hx) = (1.0 - ly, 1.0 - lx);
                let w = [hy * hx, hy * lx, ly * hx, ly * lx];
                let dy = [-hx, -lx, hx, lx];
                let dx = [-hy, hy, -ly, ly];
                for (c, (cy, cx)) in
                    [(y0, x0), (y0, x0 + 1.0), (y0 + 1.0, x0), (y0 + 1.0, x0 + 1.0)]
                        .into_iter()
                        .enumerate()
                {
                    let inside =
                        cy >= 0.0 && cy < g.height as f32 && cx >= 0.0 && cx < g.width as f32;
                    if inside {
                        index[p][c] = (cy as usize * g.width + cx as usize) as u32;
                        weight[p][c] = w[c];
                        d_row[p][c] = dy[c];
                        d_col[p][c] = dx[c];
                    }
                }
            }
        });
    Corners { index, weight, d_row, d_col }
}

/// Columns `[B, C * taps, P]` (row `c * taps + k`): the bilinear samples of every tap.
fn columns(g: &Geometry, x: &[f32], corners: &Corners) -> Vec<f32> {
    let (taps, pixels, plane) = (g.taps(), g.pixels_out(), g.height * g.width);
    let mut out = vec![0f32; g.batch * g.channels * taps * pixels];
    out.par_chunks_mut(taps * pixels).enumerate().for_each(|(bc, block)| {
        let b = bc / g.channels;
        let image = &x[bc * plane..][..plane];
        for k in 0..taps {
            let at = (b * taps + k) * pixels;
            let (index, weight) = (&corners.index[at..][..pixels], &corners.weight[at..][..pixels]);
            for (p, value) in block[k * pixels..][..pixels].iter_mut().enumerate() {
                let (i, w) = (index[p], weight[p]);
                *value = w[0] * image[i[0] as usize]
                    + w[1] * image[i[1] as usize]
                    + w[2] * image[i[2] as usize]
                    + w[3] * image[i[3] as usize];
            }
        }
    });
    out
}

/// Gradient of the input from the columns' gradient (scatter-add of the bilinear weights).
fn input_gradient(g: &Geometry, grad_columns: &[f32], corners: &Corners) -> Vec<f32> {
    let (taps, pixels, plane) = (g.taps(), g.pixels_out(), g.height * g.width);
    let mut out = vec![0f32; g.batch * g.channels * plane];
    out.par_chunks_mut(plane).enumerate().for_each(|(bc, image)| {
        let b = bc / g.channels;
        let block = &grad_columns[bc * taps * pixels..][..taps * pixels];
        for k in 0..taps {
            let at = (b * taps + k) * pixels;
            let (index, weight) = (&corners.index[at..][..pixels], &corners.weight[at..][..pixels]);
            for (p, &grad) in block[k * pixels..][..pixels].iter().enumerate() {
                for c in 0..4 {
                    image[index[p][c] as usize] += weight[p][c] * grad;
                }
            }
        }
    });
    out
}

/// Gradient of the offsets `[B, 2 taps, H_out, W_out]` from the columns' gradient.
fn offset_gradient(g: &Geometry, x: &[f32], grad_columns: &[f32], corners: &Corners) -> Vec<f32> {
    let (taps, pixels, plane) = (g.taps(), g.pixels_out(), g.height * g.width);
    let mut out = vec![0f32; g.batch * 2 * taps * pixels];
    out.par_chunks_mut(2 * pixels).enumerate().for_each(|(bk, pair)| {
        let (b, k) = (bk / taps, bk % taps);
        let at = bk * pixels;
        let index = &corners.index[at..][..pixels];
        let (d_row, d_col) = (&corners.d_row[at..][..pixels], &corners.d_col[at..][..pixels]);
        let (rows, cols) = pair.split_at_mut(pixels);
        for c in 0..g.channels {
            let image = &x[(b * g.channels + c) * plane..][..plane];
            let grad = &grad_columns[((b * g.channels + c) * taps + k) * pixels..][..pixels];
            for p in 0..pixels {
                let i = index[p];
                let v = [
                    image[i[0] as usize],
                    image[i[1] as usize],
                    image[i[2] as usize],
                    image[i[3] as usize],
                ];
                let (dr, dc) = (d_row[p], d_col[p]);
                rows[p] += grad[p] * (dr[0] * v[0] + dr[1] * v[1] + dr[2] * v[2] + dr[3] * v[3]);
                cols[p] += grad[p] * (dc[0] * v[0] + dc[1] * v[1] + dc[2] * v[2] + dc[3] * v[3]);
            }
        }
    });
    out
}

fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().expect("f32 tensor")
}

fn flex(t: FlexTensor) -> Tensor<4> {
    from_plain(t)
}

fn unflex(t: Tensor<4>) -> FlexTensor {
    to_plain(t)
}

/// [`columns`] as a `[B, C taps, P]` tensor on `device`.
fn columns_tensor(g: &Geometry, x: &[f32], corners: &Corners, device: &Device) -> Tensor<3> {
    let shape = [g.batch, g.channels * g.taps(), g.pixels_out()];
    Tensor::from_data(TensorData::new(columns(g, x, corners), shape), device)
}

/// The forward pass on plain flex tensors: `W [O, C taps] x columns [B, C taps, P]`.
fn forward(g: &Geometry, x: Tensor<4>, offset: Tensor<4>, weight: Tensor<4>) -> Tensor<4> {
    let device = x.device();
    let corners = corners(g, &host(offset));
    let rows = g.channels * g.taps();
    let columns = columns_tensor(g, &host(x), &corners, &device);
    let weight = weight.reshape([1, g.channels_out, rows]).expand([g.batch, g.channels_out, rows]);
    weight.matmul(columns).reshape([g.batch, g.channels_out, g.out[0], g.out[1]])
}

/// The gradients of `x`, `offset` and `weight` from the output's gradient.
fn backward(
    g: &Geometry,
    x: Tensor<4>,
    offset: Tensor<4>,
    weight: Tensor<4>,
    grad: Tensor<4>,
) -> (Tensor<4>, Tensor<4>, Tensor<4>) {
    let device = x.device();
    let (rows, pixels) = (g.channels * g.taps(), g.pixels_out());
    let x_host = host(x);
    let corners = corners(g, &host(offset));
    let columns = columns_tensor(g, &x_host, &corners, &device);
    let grad = grad.reshape([g.batch, g.channels_out, pixels]);
    let weight_grad = grad.clone().matmul(columns.swap_dims(1, 2)).sum_dim(0).reshape([
        g.channels_out,
        g.channels,
        g.kernel[0],
        g.kernel[1],
    ]);
    let weight_t = weight.reshape([1, g.channels_out, rows]).swap_dims(1, 2).expand([
        g.batch,
        rows,
        g.channels_out,
    ]);
    let grad_columns = host(weight_t.matmul(grad));
    let x_grad = input_gradient(g, &grad_columns, &corners);
    let offset_grad = offset_gradient(g, &x_host, &grad_columns, &corners);
    let shape_x = [g.batch, g.channels, g.height, g.width];
    let shape_offset = [g.batch, 2 * g.taps(), g.out[0], g.out[1]];
    (
        Tensor::from_data(TensorData::new(x_grad, shape_x), &device),
        Tensor::from_data(TensorData::new(offset_grad, shape_offset), &device),
        weight_grad,
    )
}

#[derive(Debug)]
struct DeformableBackward;

impl Backward<Flex, 3> for DeformableBackward {
    type State = (burn_autodiff::NodeId, burn_autodiff::NodeId, burn_autodiff::NodeId, Geometry);

    fn backward(
        self,
        ops: Ops<Self::State, 3>,
        grads: &mut Gradients,
        checkpointer: &mut Checkpointer,
    ) {
        let [node_x, node_offset, node_weight] = ops.parents;
        let grad = grads.consume::<Flex>(&ops.node);
        let (x, offset, weight, g) = ops.state;
        let x = checkpointer.retrieve_node_output::<FlexTensor>(x);
        let offset = checkpointer.retrieve_node_output::<FlexTensor>(offset);
        let weight = checkpointer.retrieve_node_output::<FlexTensor>(weight);
        let (x_grad, offset_grad, weight_grad) =
            backward(&g, flex(x), flex(offset), flex(weight), flex(grad));
        if let Some(node) = node_x {
            grads.register::<Flex>(node.id, unflex(x_grad));
        }
        if let Some(node) = node_offset {
            grads.register::<Flex>(node.id, unflex(offset_grad));
        }
        if let Some(node) = node_weight {
            grads.register::<Flex>(node.id, unflex(weight_grad));
        }
    }
}

/// Deformable convolution without modulation (one offset group, one weight group, no bias),
/// with the corners shared by all channels and a hand-written backward.
///
/// # Formula
/// ```text
/// y[b,o,p] = sum_{c,k} w[o,c,k] * bilinear(x[b,c], p*s - pad + k*d + offset[b,k,p])
/// bilinear(.) = 0 outside the image (each of the four neighbours counts only if inside)
/// ```
/// The derivative by a sampling position is the bilinear weights' derivative (one-sided at
/// integer positions, as `floor` makes it in torchvision, burn and `grid_sample`).
///
/// # Shapes
/// - `x`: `[B, C, H, W]`, `offset`: `[B, 2*kh*kw, H_out, W_out]`, `weight`: `[C_out, C, kh, kw]`
/// - output: `[B, C_out, H_out, W_out]`
///
/// # Panics
/// If the shapes disagree.
///
/// # Reference
/// torchvision `deform_conv2d` without mask; burn `deform_conv2d` (same layout).
///
/// # Difference
/// Summation order differs from burn's im2col kernel: values agree to float rounding (tested
/// against burn's kernel and the composition, values and gradients). On a backend other than
/// flex (the `ndarray` feature) it falls back to [`deform_conv2d_composed`].
pub fn deform_conv2d_shared_corners(
    x: Tensor<4>,
    offset: Tensor<4>,
    weight: Tensor<4>,
    stride: [usize; 2],
    padding: [usize; 2],
    dilation: [usize; 2],
) -> Tensor<4> {
    let [batch, channels, height, width] = x.dims();
    let [channels_out, _, kh, kw] = weight.dims();
    let [_, _, out_h, out_w] = offset.dims();
    check_shapes("deform_conv2d_shared_corners", x.dims(), offset.dims(), weight.dims());
    let expected = |size: usize, k: usize, i: usize| {
        (size + 2 * padding[i]).saturating_sub(dilation[i] * (k - 1) + 1) / stride[i] + 1
    };
    assert_eq!(
        [out_h, out_w],
        [expected(height, kh, 0), expected(width, kw, 1)],
        "deform_conv2d_shared_corners: offset's spatial size must be the convolution's output size"
    );
    let g = Geometry {
        batch,
        channels,
        height,
        width,
        channels_out,
        kernel: [kh, kw],
        out: [out_h, out_w],
        stride,
        padding,
        dilation,
    };
    match (place(&x), place(&offset), place(&weight)) {
        (Placed::Tracked(tx), Placed::Tracked(to), Placed::Tracked(tw)) => {
            let output = || {
                let plain = |t: &AdTensor| flex(t.primitive().clone());
                (unflex(forward(&g, plain(&tx), plain(&to), plain(&tw))), ())
            };
            let state = |checkpoint: &mut dyn FnMut(&AdTensor) -> _, ()| {
                (checkpoint(&tx), checkpoint(&to), checkpoint(&tw), g)
            };
            record(DeformableBackward, [tx.node(), to.node(), tw.node()], output, state)
        }
        (Placed::Plain(px), Placed::Plain(po), Placed::Plain(pw)) => {
            forward(&g, flex(px), flex(po), flex(pw))
        }
        _ => deform_conv2d_composed(x, offset, weight, None, stride, padding, dilation),
    }
}
