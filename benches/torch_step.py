"""One PyTorch training step of rows S2 and M3 at the mini profile, for timing side by side
with the Rust criterion benches in benches/train.rs (`train/m3_parts_224x64_b4/
step_before_motion`, `train/step_m3_224x64_b4/ResNet-18`). Not part of the harness: nothing
in the crate runs or imports it, and nothing here is compared numerically with the Rust step.

Written from the formulas of docs/reference-semantics.md and the structure of the Rust step
(src/train/loss.rs `step_loss_with`, src/train/config.rs at TrainProfile::Mini, src/nn/*.rs,
src/ops/*.rs); no code was taken from monodepth2 or any other project.

Usage:
    python benches/torch_step.py --row S2|M3 --threads N --steps K --warmup W [--before-motion]

What one step is (the same work as one Rust `step_bench` iteration):
- 224x64 input, batch 4, frames -1, 0, +1 (uniform [0, 1], fixed seed; jittered == plain,
  as in the Rust bench).
- Depth net: torchvision ResNet-18 (weights=None, train-mode batch norm, input
  (x - 0.45) / 0.225) and a decoder written here: five reflection-pad + 3x3 conv + ELU blocks
  pairs with nearest x2 upsampling and skip connections, channels 16/32/64/128/256, a 3x3 head
  at scales 0..3 (sigmoid for S2, raw for M3). Run on the target only, or on all three
  frames (batch 12) when M3's motion map is on.
- Pose net: a second torchvision ResNet-18 whose stem takes 6 channels (an image pair), and
  the 1x1 -> 3x3 -> 3x3 -> 1x1 pose decoder (mean over space, x 0.01, first of two 6-DoF
  predictions); pairs (-1, 0) inverted and (0, +1), two forward passes of batch 4.
- M3 with the motion map on (step 100 = config.steps, ramp 1): DML's motion-field net
  (seven 3x3 stride-2 TF-"same" convs 8 -> 1024, background head, eight refinement levels,
  learned scales, auto-masked residual) on (target, source) pairs, batch 8, fed the detached
  full-resolution depths of the target and both sources; the residual field is added to the
  rigidly moved points before projection, and its sparsity (0.08) and group smoothness (0.4)
  are taken on the field normalised by sqrt(3 mean(|residual + pose translation|^2) + 1e-12)
  (the pose translation not detached, as in the Rust code).
- Per scale: bilinear (half-pixel) upsampling to full resolution, representation (S2:
  depth = 1 / (0.01 + 9.99 sigmoid); M3: softplus), backprojection with monodepth2's KITTI
  intrinsics, projection (+1e-7), grid_sample(bilinear, border, align_corners=True),
  0.85 SSIM (3x3, reflection padding) + 0.15 L1, per-pixel minimum over the two sources,
  auto-mask against the identity errors + 1e-5 N(0, 1) tie noise (drawn per step and scale),
  mean; edge-aware smoothness 1e-3 / 2^s of the mean-normalised disparity (S2: the sigmoid
  output; M3: 1 / softplus) against the 2^s box-averaged target. Terms averaged over the 4
  scales; M3 adds 1e-6 / var(D / mean D) over the scale-0 depths of the predicted frames.
- Backward, Adam (lr 1e-4, betas 0.9/0.999, eps 1e-8) over every parameter with a
  gradient, zero_grad. The timer wraps all of it (zero_grad, loss, backward, step).

Deliberately omitted or done differently from the Rust step:
1. Values are not comparable: other initial weights (torch's RNG, not the harness's per-
   parameter ChaCha8 streams), other images and other tie noise (torch.randn, not the
   harness's seeded normal); only the amount and kind of work is mirrored.
2. The mini profile's pose warm-up (the pose net starting from S1's 100-step run) is not
   loaded: the pose net starts from random weights. The time of a step does not depend on it.
3. Kernels differ: the SSIM box mean is avg_pool2d (the Rust code sums nine shifted slices
   for bit-exactness), full reductions are torch's single .mean() (the Rust code reduces dim
   by dim), the minimum over sources is torch.min (the Rust code compares channels one by one),
   ELU and softplus are torch's (the Rust code has NaN-safe compositions), and the motion
   net's TF-"same" asymmetric padding is an explicit F.pad before the convolution.
4. The motion net's background rotation and translation outputs are computed but unused, as
   in the Rust step; its intrinsics head is not built, as in the Rust net.
5. Not mirrored at all: data loading and augmentation, the loss CSV, checkpoints, the
   divergence guard, the learning-rate schedule (constant 1e-4 at these steps anyway).
6. torch's Adam uses its default CPU implementation (per-tensor loop); the Rust step uses
   burn's Adam. Threads: torch.set_num_threads(N) (intra-op OpenMP); the Rust bench uses
   rayon with RAYON_NUM_THREADS. On a 2-core machine with another busy process, OpenMP's
   default spin-waiting made 2 threads 15x slower (19.8 s per S2 step against 1.3 s with
   OMP_WAIT_POLICY=PASSIVE); on an idle machine the default is the fastest (0.60 s against
   1.20 s with PASSIVE), so benches/compare.sh keeps PyTorch's default and is to be run on
   an idle machine. The policy in force is printed.
7. Row S2's Rust counterpart is `train/step_s2_224x64_b4/S2` in benches/train.rs
   (`step_bench(.., &config("S2"), 0)`).
"""

import argparse
import math
import os
import statistics
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F
import torchvision

WIDTH, HEIGHT, BATCH = 224, 64, 4
SCALES = 4
SSIM_WEIGHT = 0.85
SMOOTHNESS_WEIGHT = 1e-3
MIN_DEPTH, MAX_DEPTH = 0.1, 100.0
VARIANCE_WEIGHT = 1e-6
AUTO_MASK_NOISE = 1e-5
MOTION_SPARSITY_WEIGHT = 0.08
MOTION_SMOOTHNESS_WEIGHT = 0.4
MINI_STEPS = 100  # config.steps at the mini profile; the motion window is (50, 75)
MOTION_START, MOTION_FULL = MINI_STEPS // 2, MINI_STEPS * 3 // 4
INPUT_MEAN, INPUT_STD = 0.45, 0.225
DECODER_CHANNELS = [16, 32, 64, 128, 256]
MOTION_CHANNELS = [16, 32, 64, 128, 256, 512, 1024]

ROWS = {
    # representation, variance term, motion map
    "S2": {"softplus": False, "variance": False, "motion": False},
    "M3": {"softplus": True, "variance": True, "motion": True},
}


# --- networks -------------------------------------------------------------------------------


class ResNetFeatures(nn.Module):
    """torchvision ResNet-18 returning the five feature maps f0..f4 of `images` in [0, 1]."""

    def __init__(self, input_images: int):
        super().__init__()
        net = torchvision.models.resnet18(weights=None)
        if input_images != 1:
            stem = nn.Conv2d(3 * input_images, 64, 7, stride=2, padding=3, bias=False)
            nn.init.kaiming_normal_(stem.weight, mode="fan_out", nonlinearity="relu")
            net.conv1 = stem
        del net.fc, net.avgpool  # not part of the encoder (no parameter without a gradient)
        self.net = net

    def forward(self, x):
        n = self.net
        x = (x - INPUT_MEAN) / INPUT_STD
        f0 = n.relu(n.bn1(n.conv1(x)))
        f1 = n.layer1(n.maxpool(f0))
        f2 = n.layer2(f1)
        f3 = n.layer3(f2)
        f4 = n.layer4(f3)
        return [f0, f1, f2, f3, f4]


class PadConvElu(nn.Module):
    """Reflection pad 1, 3x3 convolution with bias, ELU."""

    def __init__(self, cin, cout):
        super().__init__()
        self.conv = nn.Conv2d(cin, cout, 3)

    def forward(self, x):
        return F.elu(self.conv(F.pad(x, (1, 1, 1, 1), mode="reflect")))


class DepthDecoder(nn.Module):
    """The monodepth2-style decoder: from f4 up to half resolution, one head per scale 0..3."""

    def __init__(self, enc_channels, sigmoid_head: bool):
        super().__init__()
        self.sigmoid_head = sigmoid_head
        self.first = nn.ModuleList()
        self.second = nn.ModuleList()
        for i in range(5):
            cin = enc_channels[4] if i == 4 else DECODER_CHANNELS[i + 1]
            self.first.append(PadConvElu(cin, DECODER_CHANNELS[i]))
            skip = enc_channels[i - 1] if i > 0 else 0
            self.second.append(PadConvElu(DECODER_CHANNELS[i] + skip, DECODER_CHANNELS[i]))
        self.heads = nn.ModuleList(nn.Conv2d(DECODER_CHANNELS[s], 1, 3) for s in range(SCALES))

    def forward(self, features):
        x = features[4]
        outputs = [None] * SCALES
        for i in range(4, -1, -1):
            x = self.first[i](x)
            x = F.interpolate(x, scale_factor=2, mode="nearest")
            if i > 0:
                x = torch.cat([x, features[i - 1]], 1)
            x = self.second[i](x)
            if i < SCALES:
                raw = self.heads[i](F.pad(x, (1, 1, 1, 1), mode="reflect"))
                outputs[i] = torch.sigmoid(raw) if self.sigmoid_head else raw
        return outputs


class PoseNet(nn.Module):
    """Two-frame ResNet-18 and the pose decoder: (first, second) -> axis-angle, translation."""

    def __init__(self):
        super().__init__()
        self.encoder = ResNetFeatures(2)
        self.squeeze = nn.Conv2d(512, 256, 1)
        self.pose0 = nn.Conv2d(256, 256, 3, padding=1)
        self.pose1 = nn.Conv2d(256, 256, 3, padding=1)
        self.pose2 = nn.Conv2d(256, 12, 1)

    def forward(self, first, second):
        f4 = self.encoder(torch.cat([first, second], 1))[4]
        x = F.relu(self.squeeze(f4))
        x = F.relu(self.pose0(x))
        x = F.relu(self.pose1(x))
        pose = self.pose2(x).mean(dim=(2, 3)) * 0.01
        return pose[:, 0:3], pose[:, 3:6]


def same_pad(x, stride, kernel=3):
    """TF 'SAME' padding (asymmetric: the extra pixel at the end)."""
    pads = []
    for size in (x.shape[3], x.shape[2]):  # F.pad order: last dim first
        out = -(-size // stride)
        total = max((out - 1) * stride + kernel - size, 0)
        pads += [total // 2, total - total // 2]
    return F.pad(x, pads)


class SameConv(nn.Conv2d):
    def forward(self, x):
        k = self.kernel_size[0]
        if k == 1:
            return super().forward(x)
        return F.conv2d(same_pad(x, self.stride[0], k), self.weight, self.bias, self.stride)


class RefineBlock(nn.Module):
    def __init__(self, level_channels):
        super().__init__()
        m = max(level_channels, 4)
        self.conv_a = SameConv(3 + level_channels, m, 3)
        self.conv_b1 = SameConv(3 + level_channels, m, 3)
        self.conv_b2 = SameConv(m, m, 3)
        self.bottleneck = nn.Conv2d(2 * m, 3, 1, bias=False)

    def forward(self, field, level):
        up = F.interpolate(field, size=level.shape[2:], mode="bilinear", align_corners=True)
        c = torch.cat([up, level], 1)
        a = F.relu(self.conv_a(c))
        b = F.relu(self.conv_b2(F.relu(self.conv_b1(c))))
        return up + self.bottleneck(torch.cat([a, b], 1))


class MotionNet(nn.Module):
    """DML's motion-field net (cascade): RGB-D of two frames -> residual translation field."""

    def __init__(self):
        super().__init__()
        cin, convs = 8, []
        for cout in MOTION_CHANNELS:
            convs.append(SameConv(cin, cout, 3, stride=2))
            cin = cout
        self.encoder = nn.ModuleList(convs)
        self.background_motion = nn.Conv2d(1024, 6, 1, bias=False)
        self.residual_init = nn.Conv2d(6, 3, 1)
        levels = list(reversed(MOTION_CHANNELS)) + [8]
        self.refine = nn.ModuleList(RefineBlock(c) for c in levels)
        self.rotation_scale = nn.Parameter(torch.tensor([0.01]))
        self.translation_scale = nn.Parameter(torch.tensor([0.01]))

    def forward(self, rgb1, depth1, rgb2, depth2):
        x = torch.cat([rgb1, depth1, rgb2, depth2], 1)
        levels = [x]
        for conv in self.encoder:
            x = F.relu(conv(x))
            levels.append(x)
        background = self.background_motion(x.mean(dim=(2, 3), keepdim=True))
        field = self.residual_init(background)
        for block, level in zip(self.refine, reversed(levels)):
            field = block(field, level)
        constrain = lambda v: F.relu(v - 0.001) + 0.001  # noqa: E731
        rotation = background.flatten(1)[:, 0:3] * constrain(self.rotation_scale)
        translation_scale = constrain(self.translation_scale)
        translation = background.flatten(1)[:, 3:6] * translation_scale
        residual = field * translation_scale.view(1, 1, 1, 1)
        # DML's auto-mask: keep pixels whose residual norm exceeds the mean norm.
        norm = residual.pow(2).sum(1, keepdim=True).sqrt()
        residual = residual * (norm > norm.mean()).float()
        return rotation, translation, residual


# --- geometry and loss terms ----------------------------------------------------------------


def intrinsics(b, w, h):
    fx, fy, cx, cy = (float(torch.tensor(v, dtype=torch.float32)) for v in
                      (0.58 * w, 1.92 * h, 0.5 * w, 0.5 * h))
    k = torch.tensor([[fx, 0, cx, 0], [0, fy, cy, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    inv = torch.tensor([[1 / fx, 0, -cx / fx, 0], [0, 1 / fy, -cy / fy, 0], [0, 0, 1, 0],
                        [0, 0, 0, 1]])
    return k.expand(b, 4, 4), inv.expand(b, 4, 4)


def pixel_grid(h, w):
    v, u = torch.meshgrid(torch.arange(h, dtype=torch.float32),
                          torch.arange(w, dtype=torch.float32), indexing="ij")
    return torch.stack([u.flatten(), v.flatten(), torch.ones(h * w)], 0).unsqueeze(0)


def rotation_matrix(v):
    """Rodrigues, `v` [B, 3] -> [B, 4, 4]."""
    angle = v.pow(2).sum(1, keepdim=True).clamp_min(1e-30).sqrt()
    axis = v / (angle + 1e-7)
    c, s = torch.cos(angle), torch.sin(angle)
    one_c = 1 - c
    x, y, z = axis[:, 0:1], axis[:, 1:2], axis[:, 2:3]
    zero = torch.zeros_like(x)
    rows = [
        [x * x * one_c + c, x * y * one_c - z * s, z * x * one_c + y * s, zero],
        [x * y * one_c + z * s, y * y * one_c + c, y * z * one_c - x * s, zero],
        [z * x * one_c - y * s, y * z * one_c + x * s, z * z * one_c + c, zero],
        [zero, zero, zero, torch.ones_like(x)],
    ]
    return torch.stack([torch.cat(r, 1) for r in rows], 1)


def transform(axisangle, translation, invert):
    r = rotation_matrix(axisangle)
    b = axisangle.shape[0]
    t = torch.eye(4).repeat(b, 1, 1)
    t[:, 0:3, 3] = -translation if invert else translation
    return r.transpose(1, 2) @ t if invert else t @ r


def warp_grid(depth, inv_k, k, pose, motion, h, w, pixels):
    b = depth.shape[0]
    rays = inv_k[:, 0:3, 0:3] @ pixels.expand(b, 3, h * w)
    points = torch.cat([depth.view(b, 1, h * w) * rays, torch.ones(b, 1, h * w)], 1)
    moved = (pose @ points)[:, 0:3]
    if motion is not None:
        moved = moved + motion
    cam = k[:, 0:3, 0:3] @ moved
    z = cam[:, 2:3] + 1e-7
    x = cam[:, 0:1] / z / (w - 1)
    y = cam[:, 1:2] / z / (h - 1)
    grid = (torch.cat([x, y], 1) - 0.5) * 2
    return grid.view(b, 2, h, w).permute(0, 2, 3, 1)


def ssim_loss(x, y):
    x = F.pad(x, (1, 1, 1, 1), mode="reflect")
    y = F.pad(y, (1, 1, 1, 1), mode="reflect")
    avg = lambda t: F.avg_pool2d(t, 3, 1)  # noqa: E731
    mu_x, mu_y = avg(x), avg(y)
    s_x = avg(x * x) - mu_x * mu_x
    s_y = avg(y * y) - mu_y * mu_y
    s_xy = avg(x * y) - mu_x * mu_y
    n = (2 * mu_x * mu_y + 1e-4) * (2 * s_xy + 9e-4)
    d = (mu_x * mu_x + mu_y * mu_y + 1e-4) * (s_x + s_y + 9e-4)
    return ((1 - n / d) / 2).clamp(0, 1)


def photometric_error(pred, target):
    l1 = (target - pred).abs().mean(1, keepdim=True)
    ssim = ssim_loss(pred, target).mean(1, keepdim=True)
    return SSIM_WEIGHT * ssim + (1 - SSIM_WEIGHT) * l1


def edge_aware_smoothness(disp, image):
    disp = disp / (disp.mean(dim=(2, 3), keepdim=True) + 1e-7)
    dx = (disp[..., :, :-1] - disp[..., :, 1:]).abs()
    dy = (disp[..., :-1, :] - disp[..., 1:, :]).abs()
    gx = (image[..., :, :-1] - image[..., :, 1:]).abs().mean(1, keepdim=True)
    gy = (image[..., :-1, :] - image[..., 1:, :]).abs().mean(1, keepdim=True)
    return (dx * torch.exp(-gx)).mean() + (dy * torch.exp(-gy)).mean()


def sqrt_sparsity(t):
    a = t.abs()
    m = a.mean(dim=(2, 3), keepdim=True).detach()
    return (2 * m * torch.sqrt(a / (m + 1e-24) + 1)).mean()


def motion_smoothness(t):
    kept = t[:, :, 1:, 1:]
    d1 = kept - t[:, :, :-1, 1:]
    d2 = kept - t[:, :, 1:, :-1]
    return torch.sqrt(1e-24 + d1 * d1 + d2 * d2).mean()


# --- the step -------------------------------------------------------------------------------


class Model(nn.Module):
    def __init__(self, row):
        super().__init__()
        self.row = row
        self.depth_encoder = ResNetFeatures(1)
        self.depth_decoder = DepthDecoder([64, 64, 128, 256, 512], not row["softplus"])
        self.pose = PoseNet()
        self.motion = MotionNet() if row["motion"] else None

    def representation(self, x):
        if self.row["softplus"]:
            return F.softplus(x)
        return 1 / (1 / MAX_DEPTH + (1 / MIN_DEPTH - 1 / MAX_DEPTH) * x)


def ramp(step):
    if step <= MOTION_START:
        return 0.0
    if step >= MOTION_FULL:
        return 1.0
    return (step - MOTION_START) / (MOTION_FULL - MOTION_START)


def step_loss(model, frames, step, noise_gen, geometry):
    """The loss of one step (src/train/loss.rs `step_loss_with` for S2 and M3)."""
    row = model.row
    target = frames[1]
    b, _, h, w = target.shape
    k, inv_k, pixels = geometry
    motion_ramp = ramp(step) if row["motion"] else 0.0
    predicted = [0, 1, 2] if motion_ramp > 0 else [1]
    outputs = model.depth_decoder(model.depth_encoder(torch.cat([frames[f] for f in predicted])))
    slot = {f: i for i, f in enumerate(predicted)}
    scales = []
    for native in outputs:
        up = native if native.shape[2] == h else F.interpolate(
            native, size=(h, w), mode="bilinear", align_corners=False)
        depth_all = model.representation(up)
        depth = {f: depth_all[i * b:(i + 1) * b] for f, i in slot.items()}
        native_target = native[slot[1] * b:(slot[1] + 1) * b]
        disparity = 1 / model.representation(native_target) if row["softplus"] else native_target
        scales.append((depth, disparity))

    poses = []
    for first, second, invert in [(0, 1, True), (1, 2, False)]:
        axisangle, translation = model.pose(frames[first], frames[second])
        poses.append(transform(axisangle, translation, invert))

    terms = []
    motion = [None, None]
    if row["motion"]:
        if motion_ramp > 0:
            d = lambda f: scales[0][0][f].detach()  # noqa: E731
            _, _, residual = model.motion(
                torch.cat([frames[1], frames[1]]), torch.cat([d(1), d(1)]),
                torch.cat([frames[0], frames[2]]), torch.cat([d(0), d(2)]))
            residual = residual * motion_ramp
            background = torch.cat([p[:, 0:3, 3] for p in poses]).view(2 * b, 3, 1, 1)
            mean_square = (residual + background).pow(2).mean(dim=(1, 2, 3), keepdim=True)
            normalised = residual / torch.sqrt(3 * mean_square + 1e-12)
            motion_terms = (MOTION_SPARSITY_WEIGHT * sqrt_sparsity(normalised),
                            MOTION_SMOOTHNESS_WEIGHT * motion_smoothness(normalised))
            motion = [residual[j * b:(j + 1) * b].reshape(b, 3, h * w) for j in range(2)]
        else:
            motion_terms = (torch.zeros(()), torch.zeros(()))

    identity = torch.cat([photometric_error(frames[0], target),
                          photometric_error(frames[2], target)], 1)

    photometric, smoothness = [], []
    for s, (depth, disparity) in enumerate(scales):
        errors = []
        for j, (pose, f) in enumerate(zip(poses, [0, 2])):
            grid = warp_grid(depth[1], inv_k, k, pose, motion[j], h, w, pixels)
            warped = F.grid_sample(frames[f], grid, mode="bilinear", padding_mode="border",
                                   align_corners=True)
            errors.append(photometric_error(warped, target))
        reduced = torch.cat(errors, 1).min(1, keepdim=True).values
        noise_gen.manual_seed(step * 4 + s)
        noise = AUTO_MASK_NOISE * torch.randn(identity.shape, generator=noise_gen)
        doubled = torch.cat([reduced, reduced], 1)
        identity_min = (identity + noise).min(1, keepdim=True).values
        reprojection_min = doubled.min(1, keepdim=True).values
        reduced = torch.where(reprojection_min < identity_min, reprojection_min, identity_min)
        photometric.append(reduced.mean())
        image = target if s == 0 else F.avg_pool2d(target, 2 ** s)
        smoothness.append(SMOOTHNESS_WEIGHT / 2 ** s * edge_aware_smoothness(disparity, image))
    terms.append(("photometric", sum(photometric) / len(photometric)))
    terms.append(("smoothness", sum(smoothness) / len(smoothness)))
    if row["variance"]:
        depths = torch.cat([scales[0][0][f] for f in sorted(scales[0][0])])
        centred = depths / depths.mean() - 1
        terms.append(("variance", VARIANCE_WEIGHT / centred.pow(2).mean()))
    if row["motion"]:
        terms += [("motion_sparsity", motion_terms[0]), ("motion_smoothness", motion_terms[1])]
    return terms


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--row", choices=sorted(ROWS), required=True)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=5, help="timed steps")
    parser.add_argument("--warmup", type=int, default=2, help="untimed steps first")
    parser.add_argument("--before-motion", action="store_true",
                        help="M3 at step 0, before the motion map starts (the Rust bench "
                             "train/m3_parts_224x64_b4/step_before_motion); default for M3 is "
                             "step 100 = config.steps, motion map on")
    args = parser.parse_args()
    if args.before_motion and args.row != "M3":
        parser.error("--before-motion is for --row M3")
    torch.set_num_threads(args.threads)
    row = ROWS[args.row]
    # The step index the Rust bench passes: S2 (suggested bench) 0, M3 config.steps or 0.
    step = MINI_STEPS if row["motion"] and not args.before_motion else 0

    torch.manual_seed(2021)
    model = Model(row).train()
    images = torch.Generator().manual_seed(5)
    frames = [torch.rand(BATCH, 3, HEIGHT, WIDTH, generator=images) for _ in range(3)]
    k, inv_k = intrinsics(BATCH, WIDTH, HEIGHT)
    geometry = (k, inv_k, pixel_grid(HEIGHT, WIDTH))
    noise_gen = torch.Generator()
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-4, betas=(0.9, 0.999), eps=1e-8)

    times = []
    for i in range(args.warmup + args.steps):
        start = time.perf_counter()
        optimizer.zero_grad(set_to_none=True)
        terms = step_loss(model, frames, step, noise_gen, geometry)
        loss = sum(t for _, t in terms)
        loss.backward()
        optimizer.step()
        elapsed = time.perf_counter() - start
        if i == 0:
            print("first step terms: " + " ".join(f"{n}={t.item():.6g}" for n, t in terms),
                  file=sys.stderr)
        if not math.isfinite(loss.item()):
            sys.exit(f"non-finite loss at step {i}")
        if i >= args.warmup:
            times.append(elapsed)
    motion = "off" if step == 0 or not row["motion"] else "on"
    print(f"torch {args.row} {WIDTH}x{HEIGHT} b{BATCH} threads={args.threads} "
          f"median_s={statistics.median(times):.4f} min_s={min(times):.4f} "
          f"max_s={max(times):.4f} steps={args.steps} warmup={args.warmup} step={step} "
          f"motion={motion} omp_wait_policy={os.environ.get('OMP_WAIT_POLICY', 'unset')} "
          f"torch={torch.__version__} torchvision={torchvision.__version__}")


if __name__ == "__main__":
    main()
