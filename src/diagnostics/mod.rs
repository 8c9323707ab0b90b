//! Truth diagnostics that only synthetic data allows: the metrics of a
//! row on a region of the image that the renderer knows (moving objects, occlusion
//! boundaries) against the rest, and the agreement of a method's mask with the truth it
//! stands for (auto-masking vs objects that move with the camera, the motion map vs the
//! moving mask). Pure functions on host values; the report reads them beside the verdicts so
//! that a disagreement with the paper can be explained.
//!
//! | module | what |
//! |---|---|
//! | [`agreement`] | precision, recall and IoU of a predicted mask against a true one |
//! | [`components`] | the record of what the brightness transform, uncertainty and motion maps did |
//! | [`frames`] | the frames with an exposure change, and those where the camera stands still |
//! | [`masks`] | the loss's masks against the truth, per image: auto-mask, minimum, consistency, motion |
//! | [`occlusion`] | what a source frame truly sees of each target pixel (occluded, out of view) |
//! | [`regions`] | depth errors inside and outside a region; depth edges as a region |
//! | [`saturation`] | the share of predicted depth at a representation's bounds, its median |

pub mod agreement;
pub mod components;
pub mod frames;
pub mod masks;
pub mod occlusion;
pub mod regions;
pub mod saturation;

pub use agreement::{MaskAgreement, mask_agreement};
pub use components::ComponentActivity;
pub use frames::{FrameClass, STILL_TRANSLATION, frame_class};
pub use masks::MaskTruth;
pub use regions::{RegionErrors, TruthRegions, depth_edges, region_errors};
pub use saturation::{BOUND_TOLERANCE, DepthBounds, Saturation, saturation};
