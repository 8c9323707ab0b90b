//! The axes of a row's loss, each spelled once: how the row's switch resolves to its term of
//! the [`LossPlan`] under the profile's constants, how `config.json` writes and reads the term
//! (the switch in `settings`, its constants in `loss`, [`LossConfig`]), and how a `row_loss`
//! golden case writes and reads it (its params, [`ParamValue`], [`ParamSource`]). Each axis
//! is one section below; [`resolve_plan`], [`plan_to_file`], [`plan_from_file`],
//! [`plan_params`] and [`plan_from_params`] compose the sections. A new variant of an axis is
//! added in its section once.
//!
//! | axis | row switch | `config.json` `loss` | `row_loss` params |
//! |---|---|---|---|
//! | representation | `representation` | `min_depth`, `max_depth`, `depth_clamp` | none (the cases use softplus) |
//! | photometric | `dw_ssim` | `ssim_weight`, `dw_ssim` | `photometric`, `ssim_weight`, `c2`, `weight_epsilon` |
//! | occlusion | `occlusion` | `occluded_penalty` | `occlusion`, `penalty` |
//! | brightness | `brightness_transform` | `brightness_weight`, `brightness_scale` | `brightness`, `brightness_weight` |
//! | auto-mask | `auto_mask` | `auto_mask_noise` | `auto_mask` |
//! | uncertainty | `uncertainty` | `uncertainty` | `uncertainty`, `sigma_scale`, `sigma_offset` |
//! | motion map | `motion_map` | `motion` | `motion`, `motion_sparsity_weight`, `motion_smoothness_weight` |
//! | regularisers | (the representation) | `smoothness_weight`, `variance_weight` | `smoothness_weight`, `variance`, `variance_weight` |
//! | warp | - | `alignment` | `align_corners` |

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::experiment::{ExperimentRow, Occlusion, Representation};
use crate::nn::pose::BRIGHTNESS_SCALE;
use crate::ops::geometry::CornerAlignment;
use crate::ops::photometric::{DEFAULT_ALPHA, WEIGHT_EPSILON, WEIGHTED_SSIM_C2};
use crate::train::loss_constants::{
    MOTION_SMOOTHNESS_WEIGHT, MOTION_SPARSITY_WEIGHT, MotionConfig, OCCLUDED_PENALTY,
    UncertaintyConfig,
};
use crate::train::plan::{
    AutoMasking, BrightnessTerm, DEFAULT_DEPTH_RANGE, DepthRange, DepthRepresentation,
    LossConstants, LossPlan, MotionTerm, OcclusionHandling, PhotometricTerm, Regularisers,
    UncertaintyTerm,
};

/// Every constant of the loss, as `config.json` writes them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LossConfig {
    /// Output scales (monodepth2: 4), each upsampled to full resolution.
    pub scales: usize,
    /// Weight of the SSIM (or DW-SSIM) term; L1 gets `1 - ssim_weight` (0.85).
    pub ssim_weight: f64,
    /// Edge-aware smoothness weight before the `1 / 2^s` factor (1e-3).
    pub smoothness_weight: f64,
    /// Scaled-disparity bounds (0.1, 100); the same values on the other rows.
    pub min_depth: f64,
    /// Scaled-disparity bounds (0.1, 100); the same values on the other rows.
    pub max_depth: f64,
    /// Depth bounds `(min, max)` of plain disparity's or softplus's clamp
    /// ([`DepthRepresentation`]); `None` for scaled disparity.
    pub depth_clamp: Option<(f64, f64)>,
    /// Weight of the inverse depth variance; `None`: off.
    pub variance_weight: Option<f64>,
    /// Weight of `sum_f (a_f - 1)^2 + b_f^2` inside the smoothness weight; `None`: off.
    pub brightness_weight: Option<f64>,
    /// The brightness transform's scale when it is not [`BRIGHTNESS_SCALE`] (the mini
    /// profile's); left out otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brightness_scale: Option<f64>,
    /// Depth-error weighted SSIM constants `(c2, weight_epsilon)`; `None`: SSIM.
    pub dw_ssim: Option<(f64, f64)>,
    /// Uncertainty form; `None`: off.
    pub uncertainty: Option<UncertaintyConfig>,
    /// Std of the auto-mask tie noise; `None`: no auto-mask.
    pub auto_mask_noise: Option<f64>,
    /// Added to the error of a source the depth-consistency mask rejects (M+D rows; the same
    /// value on the other rows).
    pub occluded_penalty: f64,
    /// Motion map; `None`: off.
    pub motion: Option<MotionConfig>,
    /// Grid-sampling convention of the warp.
    pub alignment: CornerAlignment,
}

/// One param of a `row_loss` case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    /// One of the param's registered choices.
    Choice(&'static str),
    /// A number.
    Number(f64),
    /// A boolean.
    Flag(bool),
}

/// Where a reader of a case's params gets them (the conformance adapter's case arguments).
pub trait ParamSource {
    /// The choice `name`.
    ///
    /// # Errors
    /// A missing param, or one that is not a registered choice.
    fn choice(&self, name: &str) -> Result<&str>;
    /// The finite number `name`.
    ///
    /// # Errors
    /// A missing param, or one that is not a finite number.
    fn number(&self, name: &str) -> Result<f64>;
    /// The boolean `name`.
    ///
    /// # Errors
    /// A missing param, or one that is not a boolean.
    fn flag(&self, name: &str) -> Result<bool>;
    /// The error of a value the contract does not allow (the message names the field).
    fn refuse(&self, message: String) -> Error;
}

/// The number `name`, refused when negative.
fn non_negative(src: &dyn ParamSource, name: &str) -> Result<f64> {
    let value = src.number(name)?;
    if value < 0.0 {
        return Err(src.refuse(format!("field `params.{name}`: expected >= 0, found {value}")));
    }
    Ok(value)
}

/// Whether the choice `name` is not `off`.
fn on(src: &dyn ParamSource, name: &str) -> Result<bool> {
    Ok(src.choice(name)? != "off")
}

/// Both `Some` or both `None`: a switch and its constants.
fn paired<T>(switch: bool, value: Option<T>, field: &str, name: &str) -> Result<Option<T>, String> {
    match (switch, value) {
        (true, Some(v)) => Ok(Some(v)),
        (false, None) => Ok(None),
        (true, None) => {
            Err(format!("`settings.{name}` is true: expected `loss.{field}` set, found null"))
        }
        (false, Some(_)) => {
            Err(format!("`settings.{name}` is false: expected `loss.{field}` null, found a value"))
        }
    }
}

fn range_pair(range: DepthRange) -> (f64, f64) {
    (range.min, range.max)
}

fn pair_range((min, max): (f64, f64)) -> DepthRange {
    DepthRange { min, max }
}

// ---- Representation ----------------------------------------------------------------------

fn representation(switch: Representation) -> DepthRepresentation {
    match switch {
        Representation::Disparity => {
            DepthRepresentation::Disparity { clamp: Some(DEFAULT_DEPTH_RANGE) }
        }
        Representation::ScaledDisparity => {
            DepthRepresentation::ScaledDisparity { range: DEFAULT_DEPTH_RANGE }
        }
        Representation::Softplus => DepthRepresentation::Softplus { clamp: None },
    }
}

/// `loss.min_depth`/`max_depth` (scaled disparity's range) and `loss.depth_clamp` (plain
/// disparity's and softplus's clamp).
fn representation_to_file(r: DepthRepresentation) -> (DepthRange, Option<(f64, f64)>) {
    match r {
        DepthRepresentation::ScaledDisparity { range } => (range, None),
        DepthRepresentation::Disparity { clamp } | DepthRepresentation::Softplus { clamp } => {
            (DEFAULT_DEPTH_RANGE, clamp.map(range_pair))
        }
    }
}

fn representation_from_file(
    switch: Representation,
    l: &LossConfig,
) -> Result<DepthRepresentation, String> {
    Ok(match (switch, l.depth_clamp) {
        (Representation::Disparity, clamp) => {
            DepthRepresentation::Disparity { clamp: clamp.map(pair_range) }
        }
        (Representation::Softplus, clamp) => {
            DepthRepresentation::Softplus { clamp: clamp.map(pair_range) }
        }
        (Representation::ScaledDisparity, None) => DepthRepresentation::ScaledDisparity {
            range: DepthRange { min: l.min_depth, max: l.max_depth },
        },
        (Representation::ScaledDisparity, Some(_)) => {
            return Err("scaled disparity is bounded by construction: expected \
                        `loss.depth_clamp` null, found a value"
                .into());
        }
    })
}

// ---- Photometric term ----------------------------------------------------------------------

fn photometric(dw_ssim: bool) -> PhotometricTerm {
    if dw_ssim {
        PhotometricTerm::DepthWeightedSsim {
            ssim_weight: DEFAULT_ALPHA,
            c2: WEIGHTED_SSIM_C2,
            epsilon: WEIGHT_EPSILON,
        }
    } else {
        PhotometricTerm::SsimAndL1 { ssim_weight: DEFAULT_ALPHA }
    }
}

/// `loss.dw_ssim` (`(c2, epsilon)`); `loss.ssim_weight` is the term's SSIM weight.
fn photometric_to_file(p: PhotometricTerm) -> Option<(f64, f64)> {
    match p {
        PhotometricTerm::DepthWeightedSsim { c2, epsilon, .. } => Some((c2, epsilon)),
        PhotometricTerm::SsimAndL1 { .. } => None,
    }
}

fn photometric_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<PhotometricTerm, String> {
    Ok(match paired(s.dw_ssim, l.dw_ssim, "dw_ssim", "dw_ssim")? {
        Some((c2, epsilon)) => {
            PhotometricTerm::DepthWeightedSsim { ssim_weight: l.ssim_weight, c2, epsilon }
        }
        None => PhotometricTerm::SsimAndL1 { ssim_weight: l.ssim_weight },
    })
}

fn photometric_params(p: PhotometricTerm) -> Vec<(&'static str, ParamValue)> {
    use ParamValue::{Choice, Number};
    match p {
        PhotometricTerm::SsimAndL1 { ssim_weight } => {
            vec![("photometric", Choice("ssim_l1")), ("ssim_weight", Number(ssim_weight))]
        }
        PhotometricTerm::DepthWeightedSsim { ssim_weight, c2, epsilon } => vec![
            ("photometric", Choice("dw_ssim")),
            ("ssim_weight", Number(ssim_weight)),
            ("c2", Number(c2)),
            ("weight_epsilon", Number(epsilon)),
        ],
    }
}

fn photometric_from_params(src: &dyn ParamSource) -> Result<PhotometricTerm> {
    let ssim_weight = src.number("ssim_weight")?;
    if !(0.0..=1.0).contains(&ssim_weight) {
        return Err(src.refuse(format!(
            "field `params.ssim_weight`: expected 0 <= ssim_weight <= 1, found {ssim_weight}"
        )));
    }
    Ok(match src.choice("photometric")? {
        "dw_ssim" => {
            let (c2, epsilon) = (src.number("c2")?, src.number("weight_epsilon")?);
            if !(c2 > 0.0 && epsilon > 0.0) {
                return Err(src.refuse(format!(
                    "params: expected c2 > 0 and weight_epsilon > 0, found {c2} and {epsilon}"
                )));
            }
            PhotometricTerm::DepthWeightedSsim { ssim_weight, c2, epsilon }
        }
        _ => PhotometricTerm::SsimAndL1 { ssim_weight },
    })
}

// ---- Occlusion -----------------------------------------------------------------------------

fn occlusion(switch: Occlusion) -> OcclusionHandling {
    match switch {
        Occlusion::None => OcclusionHandling::Average,
        Occlusion::MinReprojection => OcclusionHandling::MinReprojection,
        Occlusion::DepthConsistency => OcclusionHandling::DepthConsistency,
        Occlusion::Both => OcclusionHandling::Both { penalty: OCCLUDED_PENALTY },
    }
}

/// `loss.occluded_penalty`: M+D's; the same value on the other rows.
fn occlusion_to_file(o: OcclusionHandling) -> f64 {
    match o {
        OcclusionHandling::Both { penalty } => penalty,
        _ => OCCLUDED_PENALTY,
    }
}

fn occlusion_from_file(switch: Occlusion, l: &LossConfig) -> OcclusionHandling {
    match switch {
        Occlusion::Both => OcclusionHandling::Both { penalty: l.occluded_penalty },
        other => occlusion(other),
    }
}

fn occlusion_params(o: OcclusionHandling) -> Vec<(&'static str, ParamValue)> {
    use ParamValue::{Choice, Number};
    match o {
        OcclusionHandling::Average => vec![("occlusion", Choice("average"))],
        OcclusionHandling::MinReprojection => vec![("occlusion", Choice("min_reprojection"))],
        OcclusionHandling::DepthConsistency => vec![("occlusion", Choice("depth_consistency"))],
        OcclusionHandling::Both { penalty } => {
            vec![("occlusion", Choice("both")), ("penalty", Number(penalty))]
        }
    }
}

fn occlusion_from_params(src: &dyn ParamSource) -> Result<OcclusionHandling> {
    Ok(match src.choice("occlusion")? {
        "average" => OcclusionHandling::Average,
        "depth_consistency" => OcclusionHandling::DepthConsistency,
        "both" => OcclusionHandling::Both { penalty: non_negative(src, "penalty")? },
        _ => OcclusionHandling::MinReprojection,
    })
}

// ---- Brightness transform ------------------------------------------------------------------

fn brightness(switch: bool, constants: &LossConstants) -> BrightnessTerm {
    if switch {
        BrightnessTerm::Affine { weight: 1e-2, scale: constants.brightness_scale }
    } else {
        BrightnessTerm::Off
    }
}

/// `loss.brightness_weight`, and `loss.brightness_scale` when it is not [`BRIGHTNESS_SCALE`].
fn brightness_to_file(b: BrightnessTerm) -> (Option<f64>, Option<f64>) {
    match b {
        BrightnessTerm::Affine { weight, scale } => {
            (Some(weight), Some(scale).filter(|&scale| scale != BRIGHTNESS_SCALE))
        }
        BrightnessTerm::Off => (None, None),
    }
}

fn brightness_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<BrightnessTerm, String> {
    let switch = s.brightness_transform;
    Ok(match paired(switch, l.brightness_weight, "brightness_weight", "brightness_transform")? {
        Some(weight) => {
            BrightnessTerm::Affine { weight, scale: l.brightness_scale.unwrap_or(BRIGHTNESS_SCALE) }
        }
        None if l.brightness_scale.is_some() => {
            return Err("`loss.brightness_scale` without a brightness transform: expected \
                        it null, found a value"
                .into());
        }
        None => BrightnessTerm::Off,
    })
}

fn brightness_params(b: BrightnessTerm) -> Vec<(&'static str, ParamValue)> {
    use ParamValue::{Choice, Number};
    match b {
        BrightnessTerm::Off => vec![("brightness", Choice("off"))],
        BrightnessTerm::Affine { weight, .. } => {
            vec![("brightness", Choice("affine")), ("brightness_weight", Number(weight))]
        }
    }
}

fn brightness_from_params(src: &dyn ParamSource) -> Result<BrightnessTerm> {
    Ok(if on(src, "brightness")? {
        // The scale lives in the pose net, which a case does not run: its a and b are inputs.
        BrightnessTerm::Affine {
            weight: non_negative(src, "brightness_weight")?,
            scale: BRIGHTNESS_SCALE,
        }
    } else {
        BrightnessTerm::Off
    })
}

// ---- Auto-masking --------------------------------------------------------------------------

fn auto_mask(switch: bool) -> AutoMasking {
    if switch { AutoMasking::On { tie_noise_std: 1e-5 } } else { AutoMasking::Off }
}

/// `loss.auto_mask_noise`: the tie noise's std.
fn auto_mask_to_file(a: AutoMasking) -> Option<f64> {
    match a {
        AutoMasking::On { tie_noise_std } => Some(tie_noise_std),
        AutoMasking::Off => None,
    }
}

fn auto_mask_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<AutoMasking, String> {
    Ok(match paired(s.auto_mask, l.auto_mask_noise, "auto_mask_noise", "auto_mask")? {
        Some(tie_noise_std) => AutoMasking::On { tie_noise_std },
        None => AutoMasking::Off,
    })
}

fn auto_mask_params(a: AutoMasking) -> Vec<(&'static str, ParamValue)> {
    vec![("auto_mask", ParamValue::Flag(matches!(a, AutoMasking::On { .. })))]
}

/// The cases give the tie noise as an input: the term's own noise is 0.
fn auto_mask_from_params(src: &dyn ParamSource) -> Result<AutoMasking> {
    Ok(if src.flag("auto_mask")? {
        AutoMasking::On { tie_noise_std: 0.0 }
    } else {
        AutoMasking::Off
    })
}

// ---- Uncertainty ---------------------------------------------------------------------------

fn uncertainty(switch: bool, constants: &LossConstants) -> UncertaintyTerm {
    if switch { UncertaintyTerm::On(constants.uncertainty) } else { UncertaintyTerm::Off }
}

/// `loss.uncertainty`: the form `Sigma = scale sigmoid + offset`.
fn uncertainty_to_file(u: UncertaintyTerm) -> Option<UncertaintyConfig> {
    match u {
        UncertaintyTerm::On(form) => Some(form),
        UncertaintyTerm::Off => None,
    }
}

fn uncertainty_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<UncertaintyTerm, String> {
    Ok(match paired(s.uncertainty, l.uncertainty, "uncertainty", "uncertainty")? {
        Some(form) => UncertaintyTerm::On(form),
        None => UncertaintyTerm::Off,
    })
}

fn uncertainty_params(u: UncertaintyTerm) -> Vec<(&'static str, ParamValue)> {
    use ParamValue::{Choice, Number};
    match u {
        UncertaintyTerm::Off => vec![("uncertainty", Choice("off"))],
        UncertaintyTerm::On(form) => vec![
            ("uncertainty", Choice("on")),
            ("sigma_scale", Number(form.scale)),
            ("sigma_offset", Number(form.offset)),
        ],
    }
}

fn uncertainty_from_params(src: &dyn ParamSource) -> Result<UncertaintyTerm> {
    Ok(if on(src, "uncertainty")? {
        UncertaintyTerm::On(UncertaintyConfig {
            scale: src.number("sigma_scale")?,
            offset: src.number("sigma_offset")?,
        })
    } else {
        UncertaintyTerm::Off
    })
}

// ---- Motion map ----------------------------------------------------------------------------

fn motion(switch: bool, constants: &LossConstants) -> MotionTerm {
    let (start_step, full_step) = constants.motion_window;
    if switch {
        MotionTerm::On(MotionConfig {
            start_step,
            full_step,
            sparsity_weight: MOTION_SPARSITY_WEIGHT,
            smoothness_weight: MOTION_SMOOTHNESS_WEIGHT,
        })
    } else {
        MotionTerm::Off
    }
}

/// `loss.motion`: the schedule and the regularisers' weights.
fn motion_to_file(m: MotionTerm) -> Option<MotionConfig> {
    match m {
        MotionTerm::On(schedule) => Some(schedule),
        MotionTerm::Off => None,
    }
}

fn motion_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<MotionTerm, String> {
    Ok(match paired(s.motion_map, l.motion, "motion", "motion_map")? {
        Some(schedule) => MotionTerm::On(schedule),
        None => MotionTerm::Off,
    })
}

fn motion_params(m: MotionTerm) -> Vec<(&'static str, ParamValue)> {
    use ParamValue::{Choice, Number};
    match m {
        MotionTerm::Off => vec![("motion", Choice("off"))],
        MotionTerm::On(schedule) => vec![
            ("motion", Choice("on")),
            ("motion_sparsity_weight", Number(schedule.sparsity_weight)),
            ("motion_smoothness_weight", Number(schedule.smoothness_weight)),
        ],
    }
}

/// A case is one step with the map fully on (the ramp's window `(0, 1)` at step 1).
fn motion_from_params(src: &dyn ParamSource) -> Result<MotionTerm> {
    Ok(if on(src, "motion")? {
        MotionTerm::On(MotionConfig {
            start_step: 0,
            full_step: 1,
            sparsity_weight: non_negative(src, "motion_sparsity_weight")?,
            smoothness_weight: non_negative(src, "motion_smoothness_weight")?,
        })
    } else {
        MotionTerm::Off
    })
}

// ---- Regularisers and the warp ---------------------------------------------------------------

/// Smoothness 1e-3 on every row; the depth variance (1e-6) on the representations that need
/// it.
fn regularisers(switch: Representation) -> Regularisers {
    Regularisers {
        smoothness_weight: 1e-3,
        variance_weight: match switch {
            Representation::Disparity | Representation::Softplus => Some(1e-6),
            Representation::ScaledDisparity => None,
        },
    }
}

fn regularisers_params(
    r: Regularisers,
    alignment: CornerAlignment,
) -> Vec<(&'static str, ParamValue)> {
    use ParamValue::{Choice, Flag, Number};
    let mut params = vec![("smoothness_weight", Number(r.smoothness_weight))];
    params.extend(match r.variance_weight {
        None => vec![("variance", Choice("off"))],
        Some(weight) => vec![("variance", Choice("on")), ("variance_weight", Number(weight))],
    });
    params.push(("align_corners", Flag(alignment == CornerAlignment::Aligned)));
    params
}

fn regularisers_from_params(src: &dyn ParamSource) -> Result<Regularisers> {
    Ok(Regularisers {
        smoothness_weight: non_negative(src, "smoothness_weight")?,
        variance_weight: if on(src, "variance")? {
            Some(non_negative(src, "variance_weight")?)
        } else {
            None
        },
    })
}

fn alignment_from_params(src: &dyn ParamSource) -> Result<CornerAlignment> {
    Ok(if src.flag("align_corners")? {
        CornerAlignment::Aligned
    } else {
        CornerAlignment::HalfPixel
    })
}

// ---- The whole plan ------------------------------------------------------------------------

/// The loss of `row` with the profile's `constants`: each axis's term from its switch. The
/// only reader of the row's loss switches.
pub fn resolve_plan(row: &ExperimentRow, constants: LossConstants) -> LossPlan {
    LossPlan {
        scales: 4,
        representation: representation(row.representation),
        photometric: photometric(row.dw_ssim),
        brightness: brightness(row.brightness_transform, &constants),
        occlusion: occlusion(row.occlusion),
        auto_mask: auto_mask(row.auto_mask),
        uncertainty: uncertainty(row.uncertainty, &constants),
        motion: motion(row.motion_map, &constants),
        regularisers: regularisers(row.representation),
        alignment: CornerAlignment::Aligned,
    }
}

/// `config.json`'s `loss` of `plan` (its switches are [`LossPlan::settings`]).
pub fn plan_to_file(plan: &LossPlan) -> LossConfig {
    let (range, depth_clamp) = representation_to_file(plan.representation);
    let (brightness_weight, brightness_scale) = brightness_to_file(plan.brightness);
    LossConfig {
        scales: plan.scales,
        ssim_weight: plan.photometric.ssim_weight(),
        smoothness_weight: plan.regularisers.smoothness_weight,
        min_depth: range.min,
        max_depth: range.max,
        depth_clamp,
        variance_weight: plan.regularisers.variance_weight,
        brightness_weight,
        brightness_scale,
        dw_ssim: photometric_to_file(plan.photometric),
        uncertainty: uncertainty_to_file(plan.uncertainty),
        auto_mask_noise: auto_mask_to_file(plan.auto_mask),
        occluded_penalty: occlusion_to_file(plan.occlusion),
        motion: motion_to_file(plan.motion),
        alignment: plan.alignment,
    }
}

/// The plan that `settings` and `loss` of a `config.json` hold.
///
/// # Errors
/// A switch and its constants that disagree (named by field). The axes are read in a fixed
/// order (representation, photometric, brightness, occlusion, auto-mask, uncertainty,
/// motion): a file with several disagreements names the first.
pub fn plan_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<LossPlan, String> {
    let representation = representation_from_file(s.representation, l)?;
    let photometric = photometric_from_file(s, l)?;
    let brightness = brightness_from_file(s, l)?;
    let occlusion = occlusion_from_file(s.occlusion, l);
    Ok(LossPlan {
        scales: l.scales,
        representation,
        photometric,
        brightness,
        occlusion,
        auto_mask: auto_mask_from_file(s, l)?,
        uncertainty: uncertainty_from_file(s, l)?,
        motion: motion_from_file(s, l)?,
        regularisers: Regularisers {
            smoothness_weight: l.smoothness_weight,
            variance_weight: l.variance_weight,
        },
        alignment: l.alignment,
    })
}

/// The params of `plan` as a `row_loss` case writes them (every param, defaults included, so
/// a case file states the row's whole loss; the representation is the cases' softplus).
pub fn plan_params(plan: &LossPlan) -> Vec<(&'static str, ParamValue)> {
    [
        photometric_params(plan.photometric),
        occlusion_params(plan.occlusion),
        auto_mask_params(plan.auto_mask),
        brightness_params(plan.brightness),
        uncertainty_params(plan.uncertainty),
        motion_params(plan.motion),
        regularisers_params(plan.regularisers, plan.alignment),
    ]
    .concat()
}

/// The plan a `row_loss` case's params hold, with `scales` output scales and softplus depth.
///
/// # Errors
/// A missing param or a value the contract does not allow (named by `src`).
pub fn plan_from_params(src: &dyn ParamSource, scales: usize) -> Result<LossPlan> {
    let photometric = photometric_from_params(src)?;
    let occlusion = occlusion_from_params(src)?;
    Ok(LossPlan {
        scales,
        representation: DepthRepresentation::Softplus { clamp: None },
        photometric,
        brightness: brightness_from_params(src)?,
        occlusion,
        auto_mask: auto_mask_from_params(src)?,
        uncertainty: uncertainty_from_params(src)?,
        motion: motion_from_params(src)?,
        regularisers: regularisers_from_params(src)?,
        alignment: alignment_from_params(src)?,
    })
}
