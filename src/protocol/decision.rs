//! Deciding a family of comparisons together: summaries, Holm's correction, intervals,
//! verdicts and minimum detectable effects, in input order.

use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::protocol::holm::{HolmStep, holm_with};
use crate::protocol::mde::minimum_detectable_effect;
use crate::protocol::paired::{PairedComparison, Summary, summarize};
use crate::protocol::student_t;
use crate::protocol::verdict::{Interval, Reason, Verdict, classify};

/// The family-wise error rate of the "excludes 0" statements of a family.
pub const FAMILY_ALPHA: f64 = 0.05;
/// The power at which the minimum detectable effect is quoted.
pub const MDE_POWER: f64 = 0.8;

/// The protocol's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// The family-wise alpha of Holm's procedure, in (0, 1).
    pub alpha: f64,
    /// The equivalence margin in metric units (e.g. 0.005 in abs_rel), positive: a paper
    /// difference with `|paper| < margin` counts as "no change".
    pub margin: f64,
    /// The power of the minimum detectable effect, in (0, 1).
    pub power: f64,
}

impl Params {
    /// [`FAMILY_ALPHA`] and [`MDE_POWER`] with the equivalence margin `margin`. The margin
    /// has no default: it is in the metric's units and says what difference is negligible.
    pub fn with_margin(margin: f64) -> Self {
        Params { alpha: FAMILY_ALPHA, margin, power: MDE_POWER }
    }

    /// Checks the ranges documented on the fields.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the parameter, what was expected and what was found.
    pub fn validate(&self) -> Result<()> {
        let location = "protocol: parameters";
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err(Error::invalid(
                location,
                format!("expected a family-wise alpha in (0, 1), found {}", self.alpha),
            ));
        }
        if !(self.margin.is_finite() && self.margin > 0.0) {
            return Err(Error::invalid(
                location,
                format!(
                    "expected a finite positive equivalence margin (metric units), found {}",
                    self.margin
                ),
            ));
        }
        if !(self.power > 0.0 && self.power < 1.0) {
            return Err(Error::invalid(
                location,
                format!("expected a power in (0, 1), found {}", self.power),
            ));
        }
        Ok(())
    }
}

/// The test of one comparison with at least two seeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Test {
    /// The standard error `sd / sqrt(n)`.
    pub se: f64,
    /// The t statistic `mean / se` of `H0: mean = 0`.
    pub t: f64,
    /// Its unadjusted two-sided p-value (`n - 1` degrees of freedom).
    pub p_value: f64,
    /// Its place in Holm's procedure: rank, level, adjusted p-value, significance.
    pub holm: HolmStep,
    /// The interval `mean ± t_{1 - level/2, n-1} se` at `holm.level`.
    pub interval: Interval,
    /// The minimum detectable effect at `holm.level` and the protocol's power.
    pub mde: f64,
}

/// The outcome of one comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// The comparison's name.
    pub name: String,
    /// The paper's difference.
    pub paper: f64,
    /// Our differences' statistics.
    pub summary: Summary,
    /// The test; `None` when `n < 2`.
    pub test: Option<Test>,
    /// The branch of the rule taken (see [`classify`]).
    pub reason: Reason,
}

impl Decision {
    /// The verdict, from [`Decision::reason`].
    pub fn verdict(&self) -> Verdict {
        self.reason.verdict()
    }
}

/// The interval `mean ± t_{1 - level/2, n-1} se` of a summary with `n >= 2`.
///
/// # Formula
/// ```text
/// [mean - t_{1 - level/2, n-1} se,  mean + t_{1 - level/2, n-1} se]
/// ```
///
/// # Panics
/// If `summary.n < 2` or `level` is not in (0, 1).
pub fn interval(summary: &Summary, level: f64) -> Interval {
    let (Some(se), Some(df)) = (summary.se(), summary.df()) else {
        panic!("interval: expected a summary of n >= 2 seeds, found n = {}", summary.n);
    };
    assert!(level > 0.0 && level < 1.0, "interval: expected a level in (0, 1), found {level}");
    let half = student_t::critical_value(0.5 * level, df) * se;
    Interval { lower: summary.mean - half, upper: summary.mean + half }
}

/// Decides a family of comparisons together; the decisions come in input order.
///
/// # Formula
/// ```text
/// per comparison: n, mean, sd, se = sd / sqrt(n), t = mean / se, p = P(|T_{n-1}| >= |t|)
/// family: the m comparisons with n >= 2, Holm at alpha (crate::protocol::holm::holm):
///   order by p; step j tests at alpha / (m - j) whether the interval at that level
///   excludes 0; the first failure stops; level_j = alpha / (m - min(j, stop))
/// interval_j = mean_j ± t_{1 - level_j/2, n_j - 1} se_j
/// mde_j      = (t_{1 - level_j/2, n_j - 1} + t_{power, n_j - 1}) sd_j / sqrt(n_j)
/// reason_j   = classify(interval_j, paper_j, margin)
/// ```
/// So a comparison's interval excludes 0 exactly when Holm's procedure rejects its `H0:
/// mean = 0` (by construction up to the step that stops; after it because those p-values are
/// no smaller than the stopping one, so their intervals at its level contain 0, up to
/// rounding at exact ties), and the family-wise error rate of these sign statements is at
/// most `alpha`.
/// The margin statements (equivalence, effect beyond the margin) read the same interval,
/// a `1 - level_j` interval with `alpha / m <= level_j <= alpha`; they are not corrected
/// beyond that. Comparisons with `n = 1` are untested: not counted in `m`, `TooFewSeeds`.
///
/// # Errors
/// [`Error::Invalid`] when `params` is out of range, or naming the comparison when two
/// comparisons share a name or a comparison's values are invalid ([`summarize`]).
pub fn decide(comparisons: &[PairedComparison], params: &Params) -> Result<Vec<Decision>> {
    params.validate()?;
    let mut seen = BTreeMap::new();
    for (position, comparison) in comparisons.iter().enumerate() {
        if let Some(first) = seen.insert(comparison.name.as_str(), position) {
            return Err(Error::invalid(
                comparison.location(),
                format!(
                    "expected unique comparison names in a family, found this name at \
                     positions {} and {}",
                    first + 1,
                    position + 1
                ),
            ));
        }
    }
    let summaries = comparisons.iter().map(summarize).collect::<Result<Vec<_>>>()?;

    // The tested comparisons (n >= 2), as indices into `summaries`.
    let tested: Vec<usize> = (0..summaries.len()).filter(|&i| summaries[i].sd.is_some()).collect();
    let p_values: Vec<f64> = tested
        .iter()
        .map(|&i| summaries[i].p_value().expect("a tested summary has a p-value"))
        .collect();
    let steps = holm_with(&p_values, params.alpha, |k, level| {
        !interval(&summaries[tested[k]], level).contains(0.0)
    });
    let mut tests: Vec<Option<Test>> = vec![None; summaries.len()];
    for ((&i, step), p_value) in tested.iter().zip(steps).zip(p_values) {
        let summary = &summaries[i];
        let sd = summary.sd.expect("a tested summary has an sd");
        tests[i] = Some(Test {
            se: summary.se().expect("a tested summary has an se"),
            t: summary.t_statistic().expect("a tested summary has a t statistic"),
            p_value,
            holm: step,
            interval: interval(summary, step.level),
            mde: minimum_detectable_effect(sd, summary.n, step.level, params.power),
        });
    }

    Ok(comparisons
        .iter()
        .zip(summaries)
        .zip(tests)
        .map(|((comparison, summary), test)| Decision {
            name: comparison.name.clone(),
            paper: comparison.paper,
            summary,
            reason: classify(test.map(|t| t.interval), comparison.paper, params.margin),
            test,
        })
        .collect())
}
