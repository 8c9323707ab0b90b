//! Family `geometry`: rotations, transforms, backprojection, projection, sampling, warping.

use super::{case_rng, outputs, random_name};
use crate::conformance::args::CaseArgs;
use crate::conformance::format::Tolerance;
use crate::conformance::registry::{CaseSpec, FunctionSpec, Outputs, ParamDefault};
use crate::determinism::{SeedRng, uniform_range_f32, uniform_vec};
use crate::error::Result;
use crate::host::HostTensor;
use crate::ops::geometry::{self as ops, CornerAlignment, Padding};

const FAMILY: &str = "geometry";
const VEC3: [Option<usize>; 3] = [None, Some(1), Some(3)];
const MAT4: [Option<usize>; 3] = [None, Some(4), Some(4)];

/// The functions of this family.
pub fn functions() -> Vec<FunctionSpec> {
    let spec = |id, inputs, optional_inputs, params, outputs, tolerance, run, cases| FunctionSpec {
        id,
        family: FAMILY,
        inputs,
        optional_inputs,
        params,
        outputs,
        tolerance,
        run,
        cases,
    };
    let tight = Tolerance { abs: 1e-6, rel: 1e-5 };
    vec![
        spec("rot_from_axisangle", &["axisangle"], &[], &[], &["rot"], tight, run_rot, cases_rot),
        spec(
            "transformation_from_parameters",
            &["axisangle", "translation"],
            &[],
            &[("invert", ParamDefault::Bool(false))],
            &["transform"],
            tight,
            run_transform,
            cases_transform,
        ),
        spec(
            "backproject_depth",
            &["depth", "inv_k"],
            &[],
            &[],
            &["cam_points"],
            tight,
            run_backproject,
            cases_backproject,
        ),
        spec(
            "transform_points",
            &["cam_points", "transform"],
            &["motion"],
            &[],
            &["points"],
            tight,
            run_transform_points,
            cases_transform_points,
        ),
        spec(
            "project_3d",
            &["cam_points", "k", "transform"],
            &[],
            &[("height", ParamDefault::RequiredNumber), ("width", ParamDefault::RequiredNumber)],
            &["pix_coords", "z"],
            Tolerance { abs: 1e-5, rel: 1e-5 },
            run_project,
            cases_project,
        ),
        spec(
            "bilinear_sample",
            &["image", "grid"],
            &[],
            &[
                ("align_corners", ParamDefault::Bool(true)),
                ("padding", ParamDefault::Choice(&["border", "zeros"])),
            ],
            &["out"],
            Tolerance { abs: 1e-5, rel: 1e-5 },
            run_sample,
            cases_sample,
        ),
        spec(
            "inverse_warp",
            &["source", "depth", "transform", "k", "inv_k"],
            &[],
            &[("align_corners", ParamDefault::Bool(true))],
            &["warped"],
            Tolerance { abs: 1e-4, rel: 1e-4 },
            run_warp,
            cases_warp,
        ),
    ]
}

pub(super) fn alignment(args: &CaseArgs<'_>) -> Result<CornerAlignment> {
    Ok(if args.flag("align_corners")? {
        CornerAlignment::Aligned
    } else {
        CornerAlignment::HalfPixel
    })
}

/// Checks that every named input has batch size `b`.
fn same_batch(args: &CaseArgs<'_>, names: &[&str]) -> Result<usize> {
    let b = args.host(names[0])?.shape[0];
    for name in &names[1..] {
        let found = args.host(name)?.shape[0];
        if found != b {
            return Err(args.error(format!(
                "inputs `{}` and `{name}` must have the same batch size, found {b} and {found}",
                names[0]
            )));
        }
    }
    Ok(b)
}

fn run_rot(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("axisangle", &VEC3)?;
    Ok(outputs([(
        "rot",
        HostTensor::from_tensor(ops::rot_from_axisangle(args.tensor("axisangle")?)),
    )]))
}

fn run_transform(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("axisangle", &VEC3)?;
    args.shaped("translation", &VEC3)?;
    args.same_shape("axisangle", "translation")?;
    let t = ops::transformation_from_parameters(
        args.tensor("axisangle")?,
        args.tensor("translation")?,
        args.flag("invert")?,
    );
    Ok(outputs([("transform", HostTensor::from_tensor(t))]))
}

fn run_backproject(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("depth", &[None, Some(1), None, None])?;
    args.shaped("inv_k", &MAT4)?;
    same_batch(args, &["depth", "inv_k"])?;
    let points = ops::backproject_depth(args.tensor("depth")?, args.tensor("inv_k")?);
    Ok(outputs([("cam_points", HostTensor::from_tensor(points))]))
}

fn run_transform_points(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("cam_points", &[None, Some(4), None])?;
    args.shaped("transform", &MAT4)?;
    same_batch(args, &["cam_points", "transform"])?;
    let motion = match args.optional("motion") {
        None => None,
        Some(_) => {
            args.shaped("motion", &[Some(shape[0]), Some(3), Some(shape[2])])?;
            Some(args.tensor("motion")?)
        }
    };
    let points =
        ops::transform_points(args.tensor("cam_points")?, args.tensor("transform")?, motion);
    Ok(outputs([("points", HostTensor::from_tensor(points))]))
}

fn run_project(args: &CaseArgs<'_>) -> Result<Outputs> {
    let (height, width) = (args.size("height")?, args.size("width")?);
    if height < 2 || width < 2 {
        return Err(args.error(format!(
            "params: height and width must be at least 2, found {height} and {width}"
        )));
    }
    args.shaped("cam_points", &[None, Some(4), Some(height * width)])?;
    args.shaped("k", &MAT4)?;
    args.shaped("transform", &MAT4)?;
    same_batch(args, &["cam_points", "k", "transform"])?;
    let (pix, z) = ops::project_3d(
        args.tensor("cam_points")?,
        args.tensor("k")?,
        args.tensor("transform")?,
        height,
        width,
    );
    Ok(outputs([("pix_coords", HostTensor::from_tensor(pix)), ("z", HostTensor::from_tensor(z))]))
}

fn run_sample(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("image", &[None, None, None, None])?;
    args.shaped("grid", &[None, None, None, Some(2)])?;
    same_batch(args, &["image", "grid"])?;
    let padding = if args.choice("padding")? == "zeros" { Padding::Zeros } else { Padding::Border };
    let out = ops::bilinear_sample(
        args.tensor("image")?,
        args.tensor("grid")?,
        alignment(args)?,
        padding,
    );
    Ok(outputs([("out", HostTensor::from_tensor(out))]))
}

fn run_warp(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("source", &[None, None, None, None])?;
    args.shaped("depth", &[Some(shape[0]), Some(1), Some(shape[2]), Some(shape[3])])?;
    for name in ["transform", "k", "inv_k"] {
        args.shaped(name, &[Some(shape[0]), Some(4), Some(4)])?;
    }
    if shape[2] < 2 || shape[3] < 2 {
        return Err(args.error(format!(
            "inputs.source: height and width must be at least 2, found {shape:?}"
        )));
    }
    let warped = ops::inverse_warp(
        args.tensor("source")?,
        args.tensor("depth")?,
        args.tensor("transform")?,
        args.tensor("k")?,
        args.tensor("inv_k")?,
        alignment(args)?,
    );
    Ok(outputs([("warped", HostTensor::from_tensor(warped))]))
}

/// A rigid 4x4 transform `[R | t]` from axis-angle `v` and translation `t`, computed on the
/// host in f64 (independent of the tensor code under test).
fn rigid(v: [f64; 3], t: [f64; 3]) -> Vec<f32> {
    let theta = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let k = if theta > 0.0 { v.map(|x| x / theta) } else { [0.0; 3] };
    let (c, s) = (theta.cos(), theta.sin());
    let cc = 1.0 - c;
    let r = [
        [k[0] * k[0] * cc + c, k[0] * k[1] * cc - k[2] * s, k[0] * k[2] * cc + k[1] * s],
        [k[0] * k[1] * cc + k[2] * s, k[1] * k[1] * cc + c, k[1] * k[2] * cc - k[0] * s],
        [k[0] * k[2] * cc - k[1] * s, k[1] * k[2] * cc + k[0] * s, k[2] * k[2] * cc + c],
    ];
    let mut m = vec![0.0f32; 16];
    for i in 0..3 {
        for j in 0..3 {
            m[4 * i + j] = r[i][j] as f32;
        }
        m[4 * i + 3] = t[i] as f32;
    }
    m[15] = 1.0;
    m
}

fn random_rigid(rng: &mut SeedRng, angle: f32, shift: f32) -> Vec<f32> {
    let mut draw = |scale: f32| [0; 3].map(|_| uniform_range_f32(rng, -scale, scale) as f64);
    let (v, t) = (draw(angle), draw(shift));
    rigid(v, t)
}

fn intrinsics(batch: usize, width: usize, height: usize) -> (Vec<f32>, Vec<f32>) {
    let (k, inv) = ops::kitti_intrinsics(width, height);
    (k.repeat(batch), inv.repeat(batch))
}

fn identity(batch: usize) -> Vec<f32> {
    rigid([0.0; 3], [0.0; 3]).repeat(batch)
}

fn cases_rot() -> Vec<CaseSpec> {
    let name = random_name("b4");
    let data = uniform_vec(&mut case_rng("rot_from_axisangle", &name), 12, -1.0, 1.0);
    vec![
        CaseSpec::new(name).input("axisangle", vec![4, 1, 3], data),
        // Zero rotation (exactly I), a tiny one, a half turn about z, a large angle.
        CaseSpec::new("edge-zero-tiny-halfturn-large").input(
            "axisangle",
            vec![4, 1, 3],
            vec![0.0, 0.0, 0.0, 1e-8, -2e-8, 3e-8, 0.0, 0.0, std::f32::consts::PI, 2.0, -1.5, 1.0],
        ),
    ]
}

fn cases_transform() -> Vec<CaseSpec> {
    let id = "transformation_from_parameters";
    let mut cases = Vec::new();
    for invert in [false, true] {
        let name = random_name(if invert { "b3-invert" } else { "b3" });
        let mut rng = case_rng(id, &name);
        let axisangle = uniform_vec(&mut rng, 9, -0.3, 0.3);
        let translation = uniform_vec(&mut rng, 9, -1.0, 1.0);
        cases.push(
            CaseSpec::new(name)
                .input("axisangle", vec![3, 1, 3], axisangle)
                .input("translation", vec![3, 1, 3], translation)
                .flag("invert", invert),
        );
    }
    cases.push(
        CaseSpec::new("edge-zero-pose-invert")
            .input("axisangle", vec![1, 1, 3], vec![0.0; 3])
            .input("translation", vec![1, 1, 3], vec![0.0; 3])
            .flag("invert", true),
    );
    cases
}

fn cases_backproject() -> Vec<CaseSpec> {
    let name = random_name("b2h4w5");
    let depth = uniform_vec(&mut case_rng("backproject_depth", &name), 40, 1.0, 80.0);
    let (_, inv_k) = intrinsics(2, 5, 4);
    let (_, inv_k1) = intrinsics(1, 6, 3);
    vec![
        CaseSpec::new(name).input("depth", vec![2, 1, 4, 5], depth).input(
            "inv_k",
            vec![2, 4, 4],
            inv_k,
        ),
        CaseSpec::new("edge-constant-depth")
            .input("depth", vec![1, 1, 3, 6], vec![10.0; 18])
            .input("inv_k", vec![1, 4, 4], inv_k1),
    ]
}

/// Homogeneous points in front of the camera, `[b,4,n]`.
fn random_points(rng: &mut SeedRng, b: usize, n: usize) -> Vec<f32> {
    let mut data = Vec::with_capacity(b * 4 * n);
    for _ in 0..b {
        data.extend(uniform_vec(rng, n, -3.0, 3.0));
        data.extend(uniform_vec(rng, n, -1.0, 2.0));
        data.extend(uniform_vec(rng, n, 2.0, 30.0));
        data.extend(std::iter::repeat_n(1.0, n));
    }
    data
}

fn cases_transform_points() -> Vec<CaseSpec> {
    let id = "transform_points";
    let name = random_name("b2n6");
    let mut rng = case_rng(id, &name);
    let points = random_points(&mut rng, 2, 6);
    let transform = [random_rigid(&mut rng, 0.2, 1.0), random_rigid(&mut rng, 0.2, 1.0)].concat();
    let name_motion = random_name("b2n6-motion");
    let mut rng = case_rng(id, &name_motion);
    let points_m = random_points(&mut rng, 2, 6);
    let transform_m = [random_rigid(&mut rng, 0.2, 1.0), random_rigid(&mut rng, 0.2, 1.0)].concat();
    let motion = uniform_vec(&mut rng, 36, -0.5, 0.5);
    vec![
        CaseSpec::new(name).input("cam_points", vec![2, 4, 6], points.clone()).input(
            "transform",
            vec![2, 4, 4],
            transform.clone(),
        ),
        CaseSpec::new(name_motion)
            .input("cam_points", vec![2, 4, 6], points_m)
            .input("transform", vec![2, 4, 4], transform_m)
            .input("motion", vec![2, 3, 6], motion),
        CaseSpec::new("edge-zero-motion")
            .input("cam_points", vec![2, 4, 6], points)
            .input("transform", vec![2, 4, 4], transform)
            .input("motion", vec![2, 3, 6], vec![0.0; 36]),
    ]
}

fn cases_project() -> Vec<CaseSpec> {
    let id = "project_3d";
    let (h, w) = (4, 5);
    let name = random_name("b2h4w5");
    let mut rng = case_rng(id, &name);
    let points = random_points(&mut rng, 2, h * w);
    let transform = [random_rigid(&mut rng, 0.1, 0.5), random_rigid(&mut rng, 0.1, 0.5)].concat();
    let (k, _) = intrinsics(2, w, h);
    // Edge: with the identity transform, points on the rays of the corner pixels (0, 0) and
    // (W-1, H-1) project exactly onto the grid border (-1 and +1), one point lies behind the
    // camera (z < 0: mirrored coordinates, no mask) and one far outside the image.
    let (k1, inv) = intrinsics(1, 3, 2);
    let ray =
        |u: f32, v: f32, z: f32| [(u * inv[0] + inv[2]) * z, (v * inv[5] + inv[6]) * z, z, 1.0];
    let corners = [
        ray(0.0, 0.0, 5.0),
        ray(2.0, 1.0, 7.0),
        ray(1.0, 0.5, -4.0),
        ray(40.0, -30.0, 2.0),
        ray(1.0, 1.0, 1.0),
        ray(0.5, 0.5, 3.0),
    ];
    let mut edge = vec![0.0f32; 24];
    for (i, p) in corners.iter().enumerate() {
        for (row, value) in p.iter().enumerate() {
            edge[row * 6 + i] = *value;
        }
    }
    vec![
        CaseSpec::new(name)
            .input("cam_points", vec![2, 4, h * w], points)
            .input("k", vec![2, 4, 4], k)
            .input("transform", vec![2, 4, 4], transform)
            .number("height", h as f64)
            .number("width", w as f64),
        CaseSpec::new("edge-border-behind-outside")
            .input("cam_points", vec![1, 4, 6], edge)
            .input("k", vec![1, 4, 4], k1)
            .input("transform", vec![1, 4, 4], identity(1))
            .number("height", 2.0)
            .number("width", 3.0),
    ]
}

fn cases_sample() -> Vec<CaseSpec> {
    let id = "bilinear_sample";
    let mut cases = Vec::new();
    for (align, padding) in [(true, "border"), (false, "border"), (true, "zeros"), (false, "zeros")]
    {
        let name = random_name(&format!("b2c3h4w5-to-h3w4-align{align}-{padding}"));
        let mut rng = case_rng(id, &name);
        let image = uniform_vec(&mut rng, 2 * 3 * 20, 0.0, 1.0);
        let grid = uniform_vec(&mut rng, 2 * 12 * 2, -1.3, 1.3);
        cases.push(
            CaseSpec::new(name)
                .input("image", vec![2, 3, 4, 5], image)
                .input("grid", vec![2, 3, 4, 2], grid)
                .flag("align_corners", align)
                .choice("padding", padding),
        );
    }
    // Exactly on the corners and edges of the normalised range, and just outside.
    let grid = vec![
        -1.0, -1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, -1.01, 0.5, 1.01, 1.01,
    ];
    let image: Vec<f32> = (0..12).map(|v| v as f32 / 11.0).collect();
    for (align, padding) in [(true, "border"), (false, "zeros")] {
        cases.push(
            CaseSpec::new(format!("edge-corners-align{align}-{padding}"))
                .input("image", vec![1, 1, 3, 4], image.clone())
                .input("grid", vec![1, 2, 4, 2], grid.clone())
                .flag("align_corners", align)
                .choice("padding", padding),
        );
    }
    cases
}

fn cases_warp() -> Vec<CaseSpec> {
    let id = "inverse_warp";
    let (h, w) = (6, 8);
    let mut cases = Vec::new();
    for align in [true, false] {
        let name = random_name(&format!("b2c3h6w8-align{align}"));
        let mut rng = case_rng(id, &name);
        let source = uniform_vec(&mut rng, 2 * 3 * h * w, 0.0, 1.0);
        let depth = uniform_vec(&mut rng, 2 * h * w, 2.0, 20.0);
        let transform =
            [random_rigid(&mut rng, 0.02, 0.3), random_rigid(&mut rng, 0.02, 0.3)].concat();
        let (k, inv_k) = intrinsics(2, w, h);
        cases.push(
            CaseSpec::new(name)
                .input("source", vec![2, 3, h, w], source)
                .input("depth", vec![2, 1, h, w], depth)
                .input("transform", vec![2, 4, 4], transform)
                .input("k", vec![2, 4, 4], k)
                .input("inv_k", vec![2, 4, 4], inv_k)
                .flag("align_corners", align),
        );
    }
    // The identity warp: with align_corners it reproduces the source (up to the 1e-7 eps and
    // K K^-1 rounding); without it, it does not (the half-pixel convention shifts samples).
    let mut rng = case_rng(id, "edge-identity");
    let source = uniform_vec(&mut rng, 3 * h * w, 0.0, 1.0);
    let (k, inv_k) = intrinsics(1, w, h);
    for align in [true, false] {
        cases.push(
            CaseSpec::new(format!("edge-identity-constant-depth-align{align}"))
                .input("source", vec![1, 3, h, w], source.clone())
                .input("depth", vec![1, 1, h, w], vec![7.0; h * w])
                .input("transform", vec![1, 4, 4], identity(1))
                .input("k", vec![1, 4, 4], k.clone())
                .input("inv_k", vec![1, 4, 4], inv_k.clone())
                .flag("align_corners", align),
        );
    }
    cases
}
