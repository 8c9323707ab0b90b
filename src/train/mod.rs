//! The seeded training loop that reproduces the rows of the paper's Tables 2 and 3.
//!
//! # Map
//! | module | what |
//! |---|---|
//! | [`rows`] | the paper's rows, embedded from `fixtures/experiments/` |
//! | [`config`] | a row's resolved configuration under a profile (smoke, mini, full) |
//! | [`choices`] | what a command line adds to it: steps, oracle, input size, weights, image format |
//! | [`pretrained`] | ImageNet weights from a user's file for the depth and pose encoders |
//! | [`model`] | depth encoder + decoder, pose net, motion net as one module |
//! | [`oracle`] | ground-truth poses and depth of a synthetic batch (the diagnostic oracle) |
//! | [`axes`] | each axis of the loss spelled once: its resolution, its `config.json` and golden-case forms |
//! | [`plan`] | a row's loss resolved into one typed value per paper axis |
//! | [`config_file`] | the `config.json` layout of a resolved configuration |
//! | [`step`] | every network call of a step: the predictions the loss reads |
//! | [`loss_constants`] | the loss's shared constants; the uncertainty and motion terms' forms |
//! | [`loss`] | the loss of a step, one function per axis, composed from [`crate::ops`] |
//! | [`data`] | the run's data directory: generated, manifest-checked |
//! | [`inputs`] | what a run reads, opened and checked before its folder is created |
//! | [`batches`] | a split as frame triplets; a training step's batch and oracle |
//! | [`checkpoint`] | model, Adam state and run state; resume |
//! | [`run`] | the loop, the divergence guard, the outputs in `runs/<profile>/<row>/` (through [`crate::record`]) |
//! | [`run_options`] | how a run is carried out: data, folder, resume, checkpoints, curve |
//! | [`run_folder`] | a run's folder before its first step: refusals, replacement, resume |
//! | [`spent`] | the wall and CPU time a run spends, kept across resumes |
//! | [`supervision`] | what a run learns from: self-supervision or an oracle (exact poses, true depth) |
//! | [`warmup_config`] | the shared warm-up's configuration and folder |
//! | [`warmup`] | the shared warm-up the mini rows start their pose nets and depth encoders from |
//! | [`reference`] | reference points without training: the layout prior |
//! | [`test_pass`] | one pass of the trained networks over the test triplets, fed to the measurers |
//! | [`components`] | measures whether the brightness transform, the uncertainty map and the motion map act |
//! | [`mask_truth`] | measures auto-masking, min reprojection and depth consistency against the true occlusion |
//! | [`prerequisites`] | what a run starts from (the warm-up), trained before it; `run_row` |
//! | [`curve`] | the learning curve: validation-split evaluations while a run trains |
//! | [`evaluate`] | test predictions, metrics, scale ratios, constant-depth baseline |
//! | [`fingerprint`] | the CPU features that pinned checksums depend on |
//! | [`reproduce`] | the `reproduce` command: rows in turn, or the campaign as jobs |
//!
//! # Determinism
//! One run seed drives parameter initialisation (per-parameter ChaCha8 streams), the data
//! order (`rng(seed, "shuffle", epoch)`), augmentation (`(seed, epoch, sample)`) and the
//! auto-mask tie noise (`rng(seed, "train/tie_noise", 4 step + scale)`). Nothing depends on
//! time, thread count or hash order; every reduction over a large tensor goes dimension by
//! dimension (see `docs/burn-notes.md`).

pub mod axes;
pub mod batches;
pub mod checkpoint;
pub mod choices;
pub mod components;
pub mod config;
pub mod config_file;
pub mod curve;
pub mod data;
pub mod evaluate;
pub mod fingerprint;
pub mod inputs;
pub mod loss;
pub mod loss_constants;
pub mod mask_truth;
pub mod model;
pub mod oracle;
pub mod plan;
pub mod prerequisites;
pub mod pretrained;
pub mod reference;
pub mod reproduce;
pub mod rows;
pub mod run;
pub mod run_folder;
pub mod run_options;
pub mod spent;
pub mod step;
pub mod supervision;
pub mod test_pass;
pub mod warmup;
pub mod warmup_config;

pub use config::{TrainConfig, TrainProfile};
pub use prerequisites::run_row;
pub use run::RunStatus;
pub use run_options::{LearningCurve, RunOptions};
