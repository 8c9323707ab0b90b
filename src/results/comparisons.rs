//! The paper's ablations as pairs of rows: does switching one method on lower abs_rel, in the
//! paper and in our runs? `report` renders them under the results table, so the findings of
//! REPRODUCING.md rest on numbers the code computed.
//!
//! Each [`Comparison`] changes one thing between two rows of Table 2 or 3 (the rows'
//! settings say which; a test checks that each pair differs in exactly the settings its
//! `change` names). This table compares the sign of the change only, on the section's one
//! seed: a single run cannot resolve the paper's differences of a few thousandths; the
//! comparisons over several seeds are [`crate::results::preregistration`]'s.

use crate::results::rows::RowResult;

/// What an ablation switches on or replaces, named in the paper's words by [`Change::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// min reprojection
    MinReprojection,
    /// auto-mask
    AutoMask,
    /// brightness transform
    BrightnessTransform,
    /// DW-SSIM
    DwSsim,
    /// brightness transform + DW-SSIM
    BrightnessTransformAndDwSsim,
    /// scaled disparity for disparity
    ScaledDisparityForDisparity,
    /// softplus for scaled disparity
    SoftplusForScaledDisparity,
    /// depth consistency for min reprojection
    DepthConsistencyForMinReprojection,
    /// both for min reprojection
    BothForMinReprojection,
    /// uncertainty
    Uncertainty,
    /// motion map
    MotionMap,
    /// deformable convolutions
    DeformableConvolutions,
    /// deeper ResNet
    DeeperResNet,
    /// EfficientNet-B0 for ResNet-18
    EfficientNetB0ForResNet18,
    /// EfficientNet-B4 for ResNet-50
    EfficientNetB4ForResNet50,
}

impl Change {
    /// Its name in the paper's words, as the tables print it.
    pub fn name(self) -> &'static str {
        match self {
            Change::MinReprojection => "min reprojection",
            Change::AutoMask => "auto-mask",
            Change::BrightnessTransform => "brightness transform",
            Change::DwSsim => "DW-SSIM",
            Change::BrightnessTransformAndDwSsim => "brightness transform + DW-SSIM",
            Change::ScaledDisparityForDisparity => "scaled disparity for disparity",
            Change::SoftplusForScaledDisparity => "softplus for scaled disparity",
            Change::DepthConsistencyForMinReprojection => "depth consistency for min reprojection",
            Change::BothForMinReprojection => "both for min reprojection",
            Change::Uncertainty => "uncertainty",
            Change::MotionMap => "motion map",
            Change::DeformableConvolutions => "deformable convolutions",
            Change::DeeperResNet => "deeper ResNet",
            Change::EfficientNetB0ForResNet18 => "EfficientNet-B0 for ResNet-18",
            Change::EfficientNetB4ForResNet50 => "EfficientNet-B4 for ResNet-50",
        }
    }
}

/// One ablation: `with` is `base` with one method changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Comparison {
    /// What changes.
    pub change: Change,
    /// The row without it.
    pub base: &'static str,
    /// The row with it.
    pub with: &'static str,
}

const fn pair(change: Change, base: &'static str, with: &'static str) -> Comparison {
    Comparison { change, base, with }
}

/// The ablations of the paper's Tables 2 and 3, grouped by what changes.
pub const COMPARISONS: &[Comparison] = &[
    pair(Change::MinReprojection, "R0", "R1"),
    pair(Change::MinReprojection, "S0", "S1"),
    pair(Change::MinReprojection, "L0", "L1"),
    pair(Change::AutoMask, "R1", "R2"),
    pair(Change::AutoMask, "S1", "S2"),
    pair(Change::AutoMask, "L1", "L2"),
    pair(Change::AutoMask, "D0", "D1"),
    pair(Change::AutoMask, "C0", "C1"),
    pair(Change::BrightnessTransform, "R1", "R3"),
    pair(Change::BrightnessTransform, "S1", "S3"),
    pair(Change::BrightnessTransform, "L1", "L3"),
    pair(Change::DwSsim, "R2", "R4"),
    pair(Change::DwSsim, "S2", "S4"),
    pair(Change::DwSsim, "L2", "L4"),
    pair(Change::BrightnessTransformAndDwSsim, "R1", "R5"),
    pair(Change::BrightnessTransformAndDwSsim, "S1", "S5"),
    pair(Change::BrightnessTransformAndDwSsim, "L1", "L5"),
    pair(Change::ScaledDisparityForDisparity, "R2", "S2"),
    pair(Change::SoftplusForScaledDisparity, "S2", "L2"),
    pair(Change::Uncertainty, "M0", "M2"),
    pair(Change::Uncertainty, "D0", "D2"),
    pair(Change::Uncertainty, "C0", "C2"),
    pair(Change::MotionMap, "M1", "M3"),
    pair(Change::MotionMap, "M2", "M4"),
    pair(Change::MotionMap, "D1", "D3"),
    pair(Change::MotionMap, "D2", "D4"),
    pair(Change::MotionMap, "C1", "C3"),
    pair(Change::MotionMap, "C2", "C4"),
    pair(Change::DepthConsistencyForMinReprojection, "M0", "D0"),
    pair(Change::DepthConsistencyForMinReprojection, "M1", "D1"),
    pair(Change::DepthConsistencyForMinReprojection, "M3", "D3"),
    pair(Change::BothForMinReprojection, "M0", "C0"),
    pair(Change::BothForMinReprojection, "M1", "C1"),
    pair(Change::BothForMinReprojection, "M3", "C3"),
    pair(Change::DeformableConvolutions, "ResNet-18", "DeResNet-18"),
    pair(Change::DeformableConvolutions, "ResNet-50", "DeResNet-50"),
    pair(Change::DeformableConvolutions, "ResNet-101", "DeResNet-101"),
    pair(Change::DeeperResNet, "ResNet-18", "ResNet-50"),
    pair(Change::DeeperResNet, "ResNet-50", "ResNet-101"),
    pair(Change::EfficientNetB0ForResNet18, "ResNet-18", "EfficientNet-B0"),
    pair(Change::EfficientNetB4ForResNet50, "ResNet-50", "EfficientNet-B4"),
];

/// The step of the paper's printed abs_rel (three decimals).
const PRINTED_PRECISION: f64 = 0.001;

/// Whether our change of abs_rel goes the paper's way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Both lower abs_rel, or both raise it.
    SameSign,
    /// Opposite signs.
    OppositeSign,
    /// The paper prints the same abs_rel for both rows.
    PaperUnchanged,
    /// Our two runs give the same abs_rel at the paper's precision: the difference rounds to
    /// 0.000 at three decimals, the paper's printed precision, so its sign says nothing.
    OursUnchanged,
    /// One of the two rows has no finished run (and neither diverged).
    NotRun,
    /// One of the two rows diverged ([`RowResult::diverged`]): a non-finite loss stopped it,
    /// so it has no abs_rel.
    Diverged,
    /// One of the two runs predicts a constant depth ([`RowResult::constant_depth`]): its
    /// abs_rel is the baseline's, not the method's.
    ConstantDepth,
    /// The two runs were computed on different kinds of CPU
    /// ([`crate::train::run::RunChecksums::cpu`]): burn's kernels round differently there,
    /// so the difference mixes the method with the machine (as the paired comparisons,
    /// [`crate::results::preregistration::paired_comparison`], it is not counted).
    DifferentCpus,
}

impl Verdict {
    /// `paper` and `ours` are abs_rel(with) - abs_rel(base).
    pub fn of(paper: f64, ours: Option<f64>) -> Self {
        match ours {
            None => Verdict::NotRun,
            Some(_) if paper == 0.0 => Verdict::PaperUnchanged,
            Some(ours) if ours.abs() < PRINTED_PRECISION / 2.0 => Verdict::OursUnchanged,
            Some(ours) if (ours < 0.0) == (paper < 0.0) => Verdict::SameSign,
            Some(_) => Verdict::OppositeSign,
        }
    }

    fn text(self) -> &'static str {
        match self {
            Verdict::SameSign => "same sign",
            Verdict::OppositeSign => "**opposite sign**",
            Verdict::PaperUnchanged => "paper: no change",
            Verdict::OursUnchanged => "ours: no change",
            Verdict::NotRun => "not run",
            Verdict::Diverged => "a row diverged",
            Verdict::ConstantDepth => "a row's depth is constant",
            Verdict::DifferentCpus => "rows from different CPUs, not counted",
        }
    }
}

/// What keeps a measured difference of two finished runs from standing for the method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Caveat {
    /// Nothing: both runs learn and were computed on one kind of CPU.
    None,
    /// One of the two rows diverged.
    Diverged,
    /// One of the two runs predicts a constant depth.
    ConstantDepth,
    /// The runs were computed on different kinds of CPU.
    DifferentCpus,
}

/// One comparison measured on `results`: the paper's change of abs_rel, ours (both rows
/// finished), and what keeps ours from standing for the method.
struct Measured {
    comparison: Comparison,
    paper: f64,
    ours: Option<f64>,
    caveat: Caveat,
}

/// Every comparison of [`COMPARISONS`] measured on `results`.
///
/// # Panics
/// As [`render`].
fn measure(results: &[RowResult]) -> Vec<Measured> {
    let find = |id: &str| {
        results
            .iter()
            .find(|r| r.row.id == id)
            .unwrap_or_else(|| panic!("comparison row {id} is one of the 43"))
    };
    let ours = |r: &RowResult| r.run.as_ref().map(|(m, _, _)| f64::from(m.metrics.abs_rel));
    fn cpu(r: &RowResult) -> Option<&str> {
        r.run.as_ref().map(|(_, c, _)| c.cpu.as_str())
    }
    COMPARISONS
        .iter()
        .map(|&comparison| {
            let (base, with) = (find(comparison.base), find(comparison.with));
            let caveat = if base.diverged.is_some() || with.diverged.is_some() {
                Caveat::Diverged
            } else if base.constant_depth() || with.constant_depth() {
                Caveat::ConstantDepth
            } else if cpu(base).zip(cpu(with)).is_some_and(|(b, w)| b != w) {
                Caveat::DifferentCpus
            } else {
                Caveat::None
            };
            Measured {
                comparison,
                paper: with.row.paper.abs_rel - base.row.paper.abs_rel,
                ours: ours(base).zip(ours(with)).map(|(b, w)| w - b),
                caveat,
            }
        })
        .collect()
}

/// Per comparison of [`COMPARISONS`]: its label (`change: base → with`), the paper's change
/// of abs_rel and ours (`None` when a row has no finished run or predicts constant depth, or
/// the two runs were computed on different kinds of CPU).
///
/// # Panics
/// As [`render`].
pub fn differences(results: &[RowResult]) -> Vec<crate::plots::ablations::Difference> {
    measure(results)
        .into_iter()
        .map(|m| {
            let c = m.comparison;
            let ours = m.ours.filter(|_| m.caveat == Caveat::None);
            (format!("{}: {} → {}", c.change.name(), c.base, c.with), m.paper, ours)
        })
        .collect()
}

/// The markdown table of [`COMPARISONS`] over `results`, with a count of the verdicts;
/// empty when no comparison has both rows finished.
///
/// # Panics
/// If a comparison names a row that `results` does not hold (all 43 rows are collected).
pub fn render(results: &[RowResult]) -> String {
    let mut rows = String::new();
    let (mut agree, mut decided, mut both_ran) = (0, 0, false);
    for m in measure(results) {
        let (c, paper, ours_delta) = (m.comparison, m.paper, m.ours);
        both_ran |= ours_delta.is_some();
        let verdict = match m.caveat {
            Caveat::None => Verdict::of(paper, ours_delta),
            Caveat::Diverged => Verdict::Diverged,
            Caveat::ConstantDepth => Verdict::ConstantDepth,
            Caveat::DifferentCpus => Verdict::DifferentCpus,
        };
        if matches!(verdict, Verdict::SameSign | Verdict::OppositeSign) {
            decided += 1;
            agree += usize::from(verdict == Verdict::SameSign);
        }
        let ours_text = ours_delta.map(|d| format!("{d:+.3}")).unwrap_or_default();
        rows.push_str(&format!(
            "| {} | {} → {} | {paper:+.3} | {ours_text} | {} |\n",
            c.change.name(),
            c.base,
            c.with,
            verdict.text()
        ));
    }
    if !both_ran {
        return String::new();
    }
    format!(
        "The paper's ablations: change of abs_rel when one method is switched on (negative: it \
         helps). Our sign is the paper's in {agree} of the {decided} comparisons whose \
         rows both ran on one kind of CPU and differ, in the paper and in ours, at the paper's \
         printed precision (ours by 0.0005 or more; one seed; differences of a few thousandths \
         are within what a seed can change).\n\n| change | rows | paper | ours | |\n|---|---|---|---|---|\n{rows}"
    )
}
