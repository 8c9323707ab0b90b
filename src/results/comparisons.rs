//! The paper's ablations as pairs of rows: does switching one method on lower abs_rel, in the
//! paper and in our runs? `report` renders them under the results table, so the findings of
//! REPRODUCING.md rest on numbers the code computed.
//!
//! Each [`Comparison`] changes one thing between two rows of Table 2 or 3 (the rows'
//! settings say which; a test checks that each pair differs in exactly the settings its
//! `change` names). The verdict compares the sign of the change only: one
//! seed at 100 steps cannot resolve the paper's differences of a few thousandths.

use crate::results::report::RowResult;

/// One ablation: `with` is `base` with one method changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Comparison {
    /// What changes, in the paper's words.
    pub change: &'static str,
    /// The row without it.
    pub base: &'static str,
    /// The row with it.
    pub with: &'static str,
}

const fn pair(change: &'static str, base: &'static str, with: &'static str) -> Comparison {
    Comparison { change, base, with }
}

/// The ablations of the paper's Tables 2 and 3, grouped by what changes.
pub const COMPARISONS: &[Comparison] = &[
    pair("min reprojection", "R0", "R1"),
    pair("min reprojection", "S0", "S1"),
    pair("min reprojection", "L0", "L1"),
    pair("auto-mask", "R1", "R2"),
    pair("auto-mask", "S1", "S2"),
    pair("auto-mask", "L1", "L2"),
    pair("auto-mask", "D0", "D1"),
    pair("auto-mask", "C0", "C1"),
    pair("brightness transform", "R1", "R3"),
    pair("brightness transform", "S1", "S3"),
    pair("brightness transform", "L1", "L3"),
    pair("DW-SSIM", "R2", "R4"),
    pair("DW-SSIM", "S2", "S4"),
    pair("DW-SSIM", "L2", "L4"),
    pair("brightness transform + DW-SSIM", "R1", "R5"),
    pair("brightness transform + DW-SSIM", "S1", "S5"),
    pair("brightness transform + DW-SSIM", "L1", "L5"),
    pair("scaled disparity for disparity", "R2", "S2"),
    pair("softplus for scaled disparity", "S2", "L2"),
    pair("uncertainty", "M0", "M2"),
    pair("uncertainty", "D0", "D2"),
    pair("uncertainty", "C0", "C2"),
    pair("motion map", "M1", "M3"),
    pair("motion map", "M2", "M4"),
    pair("motion map", "D1", "D3"),
    pair("motion map", "D2", "D4"),
    pair("motion map", "C1", "C3"),
    pair("motion map", "C2", "C4"),
    pair("depth consistency for min reprojection", "M0", "D0"),
    pair("depth consistency for min reprojection", "M1", "D1"),
    pair("depth consistency for min reprojection", "M3", "D3"),
    pair("both for min reprojection", "M0", "C0"),
    pair("both for min reprojection", "M1", "C1"),
    pair("both for min reprojection", "M3", "C3"),
    pair("deformable convolutions", "ResNet-18", "DeResNet-18"),
    pair("deformable convolutions", "ResNet-50", "DeResNet-50"),
    pair("deformable convolutions", "ResNet-101", "DeResNet-101"),
    pair("deeper ResNet", "ResNet-18", "ResNet-50"),
    pair("deeper ResNet", "ResNet-50", "ResNet-101"),
    pair("EfficientNet-B0 for ResNet-18", "ResNet-18", "EfficientNet-B0"),
    pair("EfficientNet-B4 for ResNet-50", "ResNet-50", "EfficientNet-B4"),
];

/// The step of the paper's printed abs_rel (three decimals).
const PRINTED_PRECISION: f64 = 0.001;

/// Whether our change of abs_rel goes the paper's way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Both lower abs_rel, or both raise it.
    Agrees,
    /// Opposite signs.
    Disagrees,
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
            Some(ours) if (ours < 0.0) == (paper < 0.0) => Verdict::Agrees,
            Some(_) => Verdict::Disagrees,
        }
    }

    fn text(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Disagrees => "**disagrees**",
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
            (format!("{}: {} → {}", c.change, c.base, c.with), m.paper, ours)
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
        if matches!(verdict, Verdict::Agrees | Verdict::Disagrees) {
            decided += 1;
            agree += usize::from(verdict == Verdict::Agrees);
        }
        let ours_text = ours_delta.map(|d| format!("{d:+.3}")).unwrap_or_default();
        rows.push_str(&format!(
            "| {} | {} → {} | {paper:+.3} | {ours_text} | {} |\n",
            c.change,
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
         helps). Our sign agrees with the paper's in {agree} of the {decided} comparisons whose \
         rows both ran on one kind of CPU and differ, in the paper and in ours, at the paper's \
         printed precision (ours by 0.0005 or more; one seed; differences of a few thousandths \
         are within what a seed can change).\n\n| change | rows | paper | ours | |\n|---|---|---|---|---|\n{rows}"
    )
}
