//! The verdict table: for each claim of the paper, its pre-registered
//! comparisons with the paper's difference, ours with its interval and the protocol's
//! verdict, beside the truth diagnostic that can explain a disagreement: the same paired
//! difference of abs_rel on the pixels where the switched method is meant to act (moving
//! objects for the dynamic-object methods, depth edges for the occlusion methods, frames with
//! an exposure change for the illumination methods) against the other pixels, or, for the
//! representations, where the depth lies against its floor.

use std::path::Path;

use crate::diagnostics::RegionErrors;
use crate::error::Result;
use crate::record::RunDiagnostics;
use crate::results::comparisons::{COMPARISONS, Change};
use crate::results::preregistration::{Preregistration, RegisteredOutcome, not_decided};
use crate::results::rows::collect;
use crate::results::truth::collect_diagnostics;

/// The paper's five groups of methods (its Sec. 3), each a claim that this data can test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Claim {
    /// Disparity, scaled disparity or softplus depth.
    Representation,
    /// The brightness transform and DW-SSIM.
    Illumination,
    /// Min reprojection and depth consistency.
    Occlusion,
    /// Auto-masking, uncertainty and the motion map (the paper lists uncertainty modelling
    /// among the methods for moving objects).
    DynamicObjects,
    /// The depth encoder.
    Architecture,
}

impl Claim {
    /// Every claim, in the paper's order.
    pub const ALL: [Claim; 5] = [
        Claim::Representation,
        Claim::Illumination,
        Claim::Occlusion,
        Claim::DynamicObjects,
        Claim::Architecture,
    ];

    /// The claim a change of [`COMPARISONS`] tests.
    pub fn of(change: Change) -> Claim {
        match change {
            Change::ScaledDisparityForDisparity | Change::SoftplusForScaledDisparity => {
                Claim::Representation
            }
            Change::BrightnessTransform | Change::DwSsim | Change::BrightnessTransformAndDwSsim => {
                Claim::Illumination
            }
            Change::MinReprojection
            | Change::DepthConsistencyForMinReprojection
            | Change::BothForMinReprojection => Claim::Occlusion,
            Change::AutoMask | Change::Uncertainty | Change::MotionMap => Claim::DynamicObjects,
            Change::DeformableConvolutions
            | Change::DeeperResNet
            | Change::EfficientNetB0ForResNet18
            | Change::EfficientNetB4ForResNet50 => Claim::Architecture,
        }
    }

    /// Its name in the table.
    pub fn name(self) -> &'static str {
        match self {
            Claim::Representation => "representation",
            Claim::Illumination => "illumination",
            Claim::Occlusion => "occlusion",
            Claim::DynamicObjects => "dynamic objects",
            Claim::Architecture => "architecture",
        }
    }

    /// The truth diagnostic shown beside its comparisons.
    pub fn probe(self) -> Probe {
        match self {
            Claim::Representation => Probe::Floor,
            Claim::Illumination => Probe::Region(TruthRegion::ExposureChange),
            Claim::Occlusion => Probe::Region(TruthRegion::DepthEdges),
            Claim::DynamicObjects => Probe::Region(TruthRegion::MovingObjects),
            Claim::Architecture => Probe::None,
        }
    }
}

/// A split of the test pixels that the synthetic data's truth gives
/// ([`crate::diagnostics::TruthRegions`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TruthRegion {
    /// The moving objects' pixels against the static ones.
    MovingObjects,
    /// Pixels at a true depth edge against the rest.
    DepthEdges,
    /// The images whose triplet has an exposure change against the others.
    ExposureChange,
}

impl TruthRegion {
    /// The names of its two parts.
    pub fn parts(self) -> (&'static str, &'static str) {
        match self {
            TruthRegion::MovingObjects => ("moving objects", "static"),
            TruthRegion::DepthEdges => ("depth edges", "elsewhere"),
            TruthRegion::ExposureChange => ("exposure changes", "none"),
        }
    }

    fn of(self, d: &RunDiagnostics) -> Option<RegionErrors> {
        let regions = d.regions?;
        match self {
            TruthRegion::MovingObjects => Some(regions.moving),
            TruthRegion::DepthEdges => Some(regions.depth_edges),
            TruthRegion::ExposureChange => regions.exposure_change,
        }
    }
}

/// What the verdict table shows beside a claim's comparisons.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Probe {
    /// The paired difference inside and outside a truth region.
    Region(TruthRegion),
    /// Each row's median depth over its representation's floor (the bounds the
    /// representations differ in).
    Floor,
    /// No part of the truth isolates what the switch changes.
    None,
}

/// A probe measured over the seeds whose diagnostics hold both rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeValue {
    /// Mean over seeds of `abs_rel(with) - abs_rel(base)` inside and outside the region.
    Region {
        /// The split.
        region: TruthRegion,
        /// The mean difference inside it.
        inside: f64,
        /// The mean difference on the other pixels.
        outside: f64,
        /// The seeds that had both rows and both parts.
        seeds: usize,
    },
    /// Mean over seeds of each row's median depth / floor.
    Floor {
        /// The base row's (`None`: unbounded).
        base: Option<f64>,
        /// The switched row's (`None`: unbounded).
        with: Option<f64>,
        /// The seeds that had both rows.
        seeds: usize,
    },
}

/// `probe` for `base -> with` from each seed's diagnostics; `None` when it has no value
/// (no probe, or no seed whose diagnostics hold both rows with the region's two parts).
///
/// # Formula
/// ```text
/// inside  = mean_i (abs_rel_i(with | region) - abs_rel_i(base | region))
/// outside = mean_i (abs_rel_i(with | not region) - abs_rel_i(base | not region))
/// ```
/// over the seeds `i` whose diagnostics have both rows and both parts.
pub fn measure(
    probe: Probe,
    base: &str,
    with: &str,
    per_seed: &[Vec<RunDiagnostics>],
) -> Option<ProbeValue> {
    let pairs: Vec<(&RunDiagnostics, &RunDiagnostics)> = per_seed
        .iter()
        .filter_map(|seed| {
            let find = |id: &str| seed.iter().find(|d| d.row == id);
            Some((find(base)?, find(with)?))
        })
        .collect();
    let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len() as f64;
    match probe {
        Probe::None => None,
        Probe::Region(region) => {
            let parts = |d: &RunDiagnostics| {
                let r = region.of(d)?;
                Some((r.inside?.abs_rel as f64, r.outside?.abs_rel as f64))
            };
            let deltas: Vec<(f64, f64)> = pairs
                .iter()
                .filter_map(|(b, w)| {
                    let ((bi, bo), (wi, wo)) = (parts(b)?, parts(w)?);
                    Some((wi - bi, wo - bo))
                })
                .collect();
            (!deltas.is_empty()).then(|| ProbeValue::Region {
                region,
                inside: mean(&deltas.iter().map(|d| d.0).collect::<Vec<_>>()),
                outside: mean(&deltas.iter().map(|d| d.1).collect::<Vec<_>>()),
                seeds: deltas.len(),
            })
        }
        Probe::Floor => {
            let over = |values: Vec<Option<f32>>| {
                let values: Option<Vec<f64>> =
                    values.into_iter().map(|v| v.map(f64::from)).collect();
                values.map(|v| mean(&v))
            };
            (!pairs.is_empty()).then(|| ProbeValue::Floor {
                base: over(pairs.iter().map(|(b, _)| b.saturation.median_over_floor).collect()),
                with: over(pairs.iter().map(|(_, w)| w.saturation.median_over_floor).collect()),
                seeds: pairs.len(),
            })
        }
    }
}

impl ProbeValue {
    /// The table cell.
    pub fn cell(&self) -> String {
        let seeds = |n: usize| if n == 1 { "1 seed".to_string() } else { format!("{n} seeds") };
        match *self {
            ProbeValue::Region { region, inside, outside, seeds: n } => {
                let (inner, outer) = region.parts();
                format!("{inner} {inside:+.3}, {outer} {outside:+.3} ({})", seeds(n))
            }
            ProbeValue::Floor { base, with, seeds: n } => {
                let ratio =
                    |r: Option<f64>| r.map_or_else(|| "none".to_string(), |r| format!("{r:.1}"));
                format!("median / floor {} -> {} ({})", ratio(base), ratio(with), seeds(n))
            }
        }
    }
}

/// Each registered seed's diagnostics (of its finished rows of the current configuration),
/// in registered order.
///
/// # Errors
/// An unreadable record or `diagnostics.json` (named).
pub fn collect_registered_diagnostics(
    registration: &Preregistration,
    results_dir: &Path,
) -> Result<Vec<Vec<RunDiagnostics>>> {
    registration
        .seeds
        .iter()
        .map(|&seed| {
            let group = registration.group(seed);
            collect_diagnostics(results_dir, &group, &collect(results_dir, &group)?)
        })
        .collect()
}

/// The markdown verdict table: the registered comparisons grouped by claim, in the paper's
/// order; `outcomes` are `registration.comparisons`' in order. Empty when none has a seed.
pub fn render(
    registration: &Preregistration,
    outcomes: &[RegisteredOutcome],
    per_seed: &[Vec<RunDiagnostics>],
) -> String {
    if outcomes.iter().all(|o| o.decision.is_none()) {
        return String::new();
    }
    let mut out = format!(
        "Verdicts on the paper's claims (the pre-registered comparisons of \
         `fixtures/preregistration.json`, {} steps, seeds {:?}; ours: the mean of the paired \
         differences of abs_rel over the seeds that ran both rows, with its interval at \
         Holm's level (family-wise 95%); the truth diagnostic: the same difference on the \
         pixels where the switched method acts and on the rest, or where the depth lies \
         against its floor). A verdict *agrees* when our interval supports what the paper \
         reports (an effect in its direction, or no change beyond the margin where it sees \
         none), *disagrees* when our interval rules it out (the other direction, an effect \
         beyond the margin where the paper sees none, or no change where it sees one), and is \
         *unresolved* otherwise (the interval holds both 0 and effects beyond the margin):\n\n\
         | claim | comparison | paper | ours | interval | seeds | verdict | truth diagnostic |\n\
         |---|---|---|---|---|---|---|---|\n",
        registration.steps.map_or_else(|| "the profile's".to_string(), |s| s.to_string()),
        registration.seeds
    );
    let rows: Vec<(Claim, &RegisteredOutcome, &str, &str)> = registration
        .comparisons
        .iter()
        .zip(outcomes)
        .filter_map(|(pair, o)| {
            let change =
                COMPARISONS.iter().find(|c| c.base == pair.base && c.with == pair.with)?.change;
            Some((Claim::of(change), o, pair.base.as_str(), pair.with.as_str()))
        })
        .collect();
    for claim in Claim::ALL {
        for (_, o, base, with) in rows.iter().filter(|r| r.0 == claim) {
            let c = &o.comparison;
            let probe = measure(claim.probe(), base, with, per_seed)
                .map_or_else(|| "-".to_string(), |p| p.cell());
            let (ours, interval, verdict) = match &o.decision {
                None => (String::new(), String::new(), not_decided(o).to_string()),
                Some(d) => (
                    format!("{:+.4}", d.summary.mean),
                    d.test.as_ref().map_or_else(String::new, |t| {
                        format!("[{:+.4}, {:+.4}]", t.interval.lower, t.interval.upper)
                    }),
                    d.verdict().word().to_string(),
                ),
            };
            out.push_str(&format!(
                "| {} | {} | {:+.3} | {ours} | {interval} | {} | {verdict} | {probe} |\n",
                claim.name(),
                c.name,
                c.paper,
                c.differences.len()
            ));
        }
    }
    out
}
