//! The generator: determinism across runs and thread counts, the pinned smoke manifest,
//! ground-truth consistency and the frame-truth helper.

use monodepth_repro::data::camera::{Intrinsics, exposure};
use monodepth_repro::data::generate::generate;
use monodepth_repro::data::kitti_format::{
    Calibration, generate_depth_map, read_depth_png, read_velodyne,
};
use monodepth_repro::data::layout::{self, Side};
use monodepth_repro::data::manifest;
use monodepth_repro::data::math::Pose;
use monodepth_repro::data::profile::{DEFAULT_SEED, Profile};
use monodepth_repro::data::render::render_frame;
use monodepth_repro::data::scene::build_scene;
use monodepth_repro::data::truth::{FrameTruth, frame_truth};
use monodepth_repro::determinism::checksum_bytes;

use super::{scratch, smoke, with_snapshots};

/// sha256 of the smoke profile's manifest.json (seed 2021, 96x32). The renderer uses only
/// IEEE basic operations, sqrt and its own sine, so this holds on any IEEE-754 machine with
/// the locked image/png crate versions. Change it only with a note saying why the data changed.
const SMOKE_MANIFEST_SHA256: &str =
    "0ae02de43c03b545db3ae64e09f713bf47e554594f58b6306b6a11fa08bb38c6";

#[test]
fn smoke_manifest_is_pinned_and_verifies() {
    let report = smoke();
    assert_eq!(report.manifest_sha256, SMOKE_MANIFEST_SHA256);
    assert_eq!(Profile::Smoke.pinned_manifest_sha256(), SMOKE_MANIFEST_SHA256);
    let on_disk = std::fs::read(report.root.join("manifest.json")).unwrap();
    assert_eq!(checksum_bytes(&on_disk), SMOKE_MANIFEST_SHA256);
    assert_eq!(manifest::verify(&report.root).unwrap(), report.manifest.entries.len());
}

/// The mini profile (about 50 s of CPU): `cargo test -- --ignored mini_manifest`; `.ci/run`
/// runs it, plain `cargo test` leaves it out to stay fast.
#[test]
#[ignore = "renders the 2,640-frame mini dataset"]
fn mini_manifest_is_pinned() {
    const MINI_MANIFEST_SHA256: &str =
        "2d521053c0545e177c12f84bfb4585f0dce0493ba2cfc5b17cf5d9991a07dda5";
    let spec = Profile::Mini.spec(DEFAULT_SEED, None).unwrap();
    let report = generate(&spec, &scratch("mini").join("mini"), &|| {}).unwrap();
    assert_eq!(report.manifest_sha256, MINI_MANIFEST_SHA256);
    assert_eq!(Profile::Mini.pinned_manifest_sha256(), MINI_MANIFEST_SHA256);
    std::fs::remove_dir_all(&report.root).unwrap();
}

#[test]
fn generation_is_identical_with_one_and_two_threads() {
    let spec = Profile::Smoke.spec(7, Some((64, 32))).unwrap();
    let dir = scratch("threads");
    let run = |threads: usize, name: &str| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| generate(&spec, &dir.join(name), &|| {}).unwrap())
    };
    let one = run(1, "one");
    let two = run(2, "two");
    assert_eq!(one.manifest, two.manifest);
    assert_eq!(one.manifest_sha256, two.manifest_sha256);
    // A different seed gives different data.
    assert_ne!(one.manifest_sha256, smoke().manifest_sha256);
}

#[test]
fn a_frame_is_a_pure_function_of_seed_drive_and_frame() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let seq = &spec.sequences[1];
    let render = || {
        let scene = build_scene(spec.seed, seq);
        render_frame(&scene, 5, spec.width, spec.height, exposure(spec.seed, seq, 5))
    };
    let (a, b) = (render(), render());
    assert_eq!(a.rgb, b.rgb);
    assert_eq!(a.depth_gt, b.depth_gt);
    // And it is what the dataset holds.
    let path =
        layout::image_path(&smoke().root, &seq.folder(), 5, Side::Left, layout::ImageFormat::Png);
    let img = image::open(path).unwrap().to_rgb8();
    let flat: Vec<u8> = a.rgb.iter().flatten().copied().collect();
    assert_eq!(img.as_raw(), &flat);
}

#[test]
fn velodyne_projection_reproduces_the_sparse_ground_truth() {
    let root = &smoke().root;
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let mut total_valid = 0;
    let mut total_pixels = 0;
    for seq in &spec.sequences {
        let calib = Calibration::read(&layout::date_dir(root, &seq.folder())).unwrap();
        for frame in [0, seq.frames - 1] {
            let points = read_velodyne(&layout::velodyne_path(root, &seq.folder(), frame)).unwrap();
            let projected = generate_depth_map(&calib, &points, 2).unwrap();
            let sparse =
                read_depth_png(&layout::sparse_depth_path(root, &seq.folder(), frame, Side::Left))
                    .unwrap();
            let dense =
                read_depth_png(&layout::dense_depth_path(root, &seq.folder(), frame, Side::Left))
                    .unwrap();
            assert_eq!((projected.width, projected.height), (spec.gt_width(), spec.gt_height()));
            assert!(points.len() > projected.valid_count(), "some returns fall outside the image");
            for i in 0..sparse.data.len() {
                // Quantised like the PNG: exactly equal.
                let q = (projected.data[i] as f64 * 256.0).round() / 256.0;
                assert_eq!(q as f32, sparse.data[i], "pixel {i} of {} frame {frame}", seq.folder());
                if sparse.data[i] > 0.0 {
                    assert!((sparse.data[i] - dense.data[i]).abs() <= 1.0 / 256.0 + 1e-6);
                    assert!(sparse.data[i] <= 80.0);
                }
            }
            total_valid += sparse.valid_count();
            total_pixels += sparse.data.len();
        }
    }
    let fraction = total_valid as f64 / total_pixels as f64;
    assert!((0.03..0.08).contains(&fraction), "LiDAR density {fraction}");
}

#[test]
fn dense_ground_truth_is_capped_at_80_m_and_has_sky() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let seq = &spec.sequences[0];
    let dense =
        read_depth_png(&layout::dense_depth_path(&smoke().root, &seq.folder(), 3, Side::Left))
            .unwrap();
    let max = dense.data.iter().copied().fold(0.0f32, f32::max);
    assert!(max <= 80.0 && max > 40.0, "max depth {max}");
    let invalid = dense.data.len() - dense.valid_count();
    assert!(invalid > 0, "sky pixels are invalid");
    // The top row is sky or facade, the bottom row is road close by (camera 1.65 m high).
    let bottom = dense.at(dense.width / 2, dense.height - 1);
    let k = Intrinsics::for_size(dense.width, dense.height);
    let expected = 1.65 * k.fy / (dense.height as f64 - 1.0 - k.cy);
    assert!(
        (bottom as f64 - expected).abs() < 0.05 * expected,
        "road depth {bottom} vs {expected}"
    );
}

#[test]
fn frame_truth_matches_the_dataset_and_the_camera_moves_forward() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let truth = frame_truth(&spec, 0, 3).unwrap();
    let on_disk = read_depth_png(&layout::dense_depth_path(
        &smoke().root,
        &spec.sequences[0].folder(),
        3,
        Side::Left,
    ))
    .unwrap();
    for (exact, stored) in truth.depth_gt.iter().zip(&on_disk.data) {
        assert!((exact - stored).abs() <= 0.5 / 256.0 + 1e-5);
    }
    assert_eq!(truth.depth.len(), (spec.width * spec.height) as usize);
    assert_eq!(truth.depth[0], truth.depth_gt[0]);
    assert_eq!(truth.intrinsics.fx, 0.58 * 96.0);
    assert_eq!(truth.intrinsics.cx, 48.0);
    let forward = truth.target_to_source(1).translation;
    assert!(
        forward.z < -0.3,
        "the next camera is ahead, so target points move closer: {forward:?}"
    );
    assert!(frame_truth(&spec, 0, 0).is_err());
    assert!(frame_truth(&spec, 0, spec.sequences[0].frames - 1).is_err());
    // Drive 0 has a camera-velocity car, drive 2 exposure changes.
    assert!(truth.moving.iter().any(|&m| m));
    let exposed = (1..11).any(|f| frame_truth(&spec, 2, f).unwrap().has_exposure_change());
    assert!(exposed);
}

/// Photometric L1 errors of warping frames t-1 and t+1 into frame t with the exact depth and
/// the given target-to-source transforms (this test's own f64 projection and bilinear
/// sampling, not the crate's warp), over static pixels up to 60 m that land inside the source.
fn warp_errors(truth: &FrameTruth, transforms: [Pose; 2]) -> Vec<f64> {
    let k = truth.intrinsics;
    let (w, h) = (k.width as usize, k.height as usize);
    let mut errors = Vec::new();
    for (t, source) in transforms.iter().zip([&truth.rgb[0], &truth.rgb[2]]) {
        for v in 0..h {
            for u in 0..w {
                let d = truth.depth[v * w + u] as f64;
                if d <= 0.0 || d > 60.0 || truth.moving[v * w + u] {
                    continue;
                }
                let p = t.transform_point(k.ray(u as f64, v as f64) * d);
                let (us, vs) = (k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy);
                if !(p.z > 0.0
                    && us >= 1.0
                    && vs >= 1.0
                    && us < w as f64 - 2.0
                    && vs < h as f64 - 2.0)
                {
                    continue;
                }
                let (u0, v0) = (us.floor() as usize, vs.floor() as usize);
                let (fu, fv) = (us - u0 as f64, vs - v0 as f64);
                let at = |uu: usize, vv: usize, c: usize| source[vv * w + uu][c] as f64 / 255.0;
                let err: f64 = (0..3)
                    .map(|c| {
                        let s = (1.0 - fv) * ((1.0 - fu) * at(u0, v0, c) + fu * at(u0 + 1, v0, c))
                            + fv * ((1.0 - fu) * at(u0, v0 + 1, c) + fu * at(u0 + 1, v0 + 1, c));
                        (s - truth.rgb[1][v * w + u][c] as f64 / 255.0).abs()
                    })
                    .sum::<f64>()
                    / 3.0;
                errors.push(err);
            }
        }
    }
    errors.sort_by(f64::total_cmp);
    errors
}

fn median_and_mean(errors: &[f64]) -> (f64, f64) {
    (errors[errors.len() / 2], errors.iter().sum::<f64>() / errors.len() as f64)
}

/// The data is self-consistent: exact depth and pose reproduce the target on static pixels,
/// and swapping the two poses (a flipped pose direction) does not.
#[test]
fn exact_depth_and_pose_reproduce_the_target_on_static_pixels() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, Some((224, 64))).unwrap();
    let truth = frame_truth(&spec, 0, 4).unwrap();
    assert!(!truth.has_exposure_change());
    let right = warp_errors(&truth, [truth.target_to_source(-1), truth.target_to_source(1)]);
    let (median, mean) = median_and_mean(&right);
    // Occlusions are not masked here, so the mean carries them; the median is the static
    // majority. Measured on this frame: median 0.0025, mean 0.0182 (20,834 pixels).
    println!("warp check: {} pixels, median L1 {median:.4}, mean L1 {mean:.4}", right.len());
    assert!(right.len() > (spec.width * spec.height / 3) as usize);
    assert!(median < 0.01, "median L1 {median}");
    assert!(mean < 0.03, "mean L1 {mean}");
    let swapped = warp_errors(&truth, [truth.target_to_source(1), truth.target_to_source(-1)]);
    let (median_swapped, _) = median_and_mean(&swapped);
    println!("warp check with swapped poses: median L1 {median_swapped:.4}");
    assert!(median_swapped > 4.0 * median, "swapped poses: median L1 {median_swapped}");
}

#[test]
fn smoke_summary_snapshot() {
    let report = smoke();
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let mut kinds = std::collections::BTreeMap::<String, usize>::new();
    for name in report.manifest.entries.keys() {
        let parts: Vec<&str> = name.split('/').collect();
        let mut kind: Vec<String> = parts.iter().map(|p| p.to_string()).collect();
        if parts.len() > 2 {
            kind[0] = "<date>".into();
            kind[1] = "<drive>".into();
        } else if parts.len() == 2 && parts[0].starts_with("2030") {
            kind[0] = "<date>".into();
        }
        if parts.len() > 3 {
            let last = kind.len() - 1;
            kind[last] = kind[last].replace(|c: char| c.is_ascii_digit(), "#");
        }
        *kinds.entry(kind.join("/")).or_default() += 1;
    }
    // Per drive, frame 3: content statistics, rounded.
    let round = |x: f64| (x * 1000.0).round() / 1000.0;
    let mut drives = Vec::new();
    for seq in &spec.sequences {
        let folder = seq.folder();
        let rgb = image::open(layout::image_path(
            &report.root,
            &folder,
            3,
            Side::Left,
            layout::ImageFormat::Png,
        ))
        .unwrap()
        .to_rgb8();
        let mean: Vec<f64> = (0..3)
            .map(|c| {
                round(
                    rgb.pixels().map(|p| p[c] as f64).sum::<f64>()
                        / rgb.pixels().len() as f64
                        / 255.0,
                )
            })
            .collect();
        let dense = read_depth_png(&layout::dense_depth_path(&report.root, &folder, 3, Side::Left))
            .unwrap();
        let sparse =
            read_depth_png(&layout::sparse_depth_path(&report.root, &folder, 3, Side::Left))
                .unwrap();
        let mask = image::open(layout::moving_mask_path(&report.root, &folder, 3, Side::Left))
            .unwrap()
            .to_luma8();
        let n = dense.data.len() as f64;
        drives.push(serde_json::json!({
            "drive": folder,
            "split": seq.split.name(),
            "events": [seq.events.static_stretch, seq.events.exposure_changes, seq.events.camera_velocity_car],
            "mean_rgb": mean,
            "dense_valid": round(dense.valid_count() as f64 / n),
            "sparse_valid": round(sparse.valid_count() as f64 / n),
            "mean_depth": round(dense.data.iter().map(|&d| d as f64).sum::<f64>() / dense.valid_count() as f64),
            "moving": round(mask.pixels().filter(|p| p[0] > 0).count() as f64 / mask.pixels().len() as f64),
        }));
    }
    let splits: Vec<(String, usize)> =
        report.split_sizes.iter().map(|(s, n)| (s.name().to_string(), *n)).collect();
    with_snapshots(|| {
        insta::assert_json_snapshot!(
            "data_smoke_summary",
            serde_json::json!({ "files_by_kind": kinds, "splits": splits, "frames": report.frames, "drives_frame_3": drives })
        );
    });
}

#[test]
fn preview_writes_rgb_depth_and_mask_pngs() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let out = scratch("preview");
    let files = monodepth_repro::data::preview::write_previews(&spec, &out, 2, 3).unwrap();
    assert_eq!(files.len(), 6);
    let depth = image::open(&files[1]).unwrap().to_rgb8();
    assert_eq!(depth.dimensions(), (spec.gt_width(), spec.gt_height()));
    let distinct: std::collections::BTreeSet<[u8; 3]> = depth.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 20, "a colour map, not a constant");
}
