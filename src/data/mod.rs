//! The data: a seeded synthetic KITTI-like dataset with exact ground truth, and a loader for
//! it and for real KITTI raw in its standard layout.
//!
//! # Conventions
//! - Camera coordinates: **x right, y down, z forward**. World coordinates share these axes at
//!   the start of a drive (the road is the plane y = 0; the camera is 1.65 m above it).
//! - A pose is a **camera-to-world** 4x4 `[R | t; 0 0 0 1]`: `p_world = R p_cam + t`.
//! - Intrinsics follow monodepth2's KITTI K (reference-semantics.md 6.1): `fx = 0.58 W`,
//!   `fy = 1.92 H`, `cx = W / 2`, `cy = H / 2`, integer pixel centres; the ray through pixel
//!   `(u, v)` is `((u - cx) / fx, (v - cy) / fy, 1)`. Depth is the camera z.
//! - Ground truth is rendered at [`spec::GT_SCALE`] = 2 times the RGB resolution; input pixel
//!   `(u, v)` and ground-truth pixel `(2u, 2v)` lie on the same ray.
//!
//! # Modules
//! | module | responsibility |
//! |---|---|
//! | [`spec`], [`profile`] | what a dataset is made of; the `smoke` and `mini` presets |
//! | [`math`], [`camera`] | f64 geometry of our own (independent of `ops`), intrinsics, trajectories, exposure |
//! | [`scene`], [`texture`], [`shading`] | the analytic scene of a drive, procedural textures, colours |
//! | [`render`], [`lidar`] | the ray caster; the LiDAR pattern and calibration |
//! | [`kitti_format`], [`layout`], [`splits`] | KITTI file formats, directory layout, split files |
//! | [`split_files`] | which split files a run reads: the data root's, or `--split`'s |
//! | [`generate`], [`manifest`], [`io`] | writing a dataset atomically, its sha256 manifest |
//! | [`json_keys`] | a JSON file's keys checked for duplicates before it is parsed |
//! | [`truth`] | exact per-frame ground truth for geometry tests |
//! | [`drive_files`] | the per-drive pose and exposure files, read back (synthetic only) |
//! | [`loader`], [`image`], [`resize`], [`augment`] | samples and batches for training and evaluation |
//! | [`preview`], [`commands`] | colour-mapped previews; the `data` commands |

pub mod augment;
pub mod camera;
pub mod commands;
pub mod drive_files;
pub mod generate;
pub mod image;
pub mod io;
pub mod json_keys;
pub mod kitti_format;
pub mod layout;
pub mod lidar;
pub mod loader;
pub mod manifest;
pub mod math;
pub mod preview;
pub mod profile;
pub mod render;
pub mod resize;
pub mod scene;
pub mod shading;
pub mod spec;
pub mod split_files;
pub mod splits;
pub mod texture;
pub mod truth;
