//! One comparison's input (the paper's difference and our per-seed differences) and its
//! summary: n, mean, sample standard deviation, standard error, t statistic, p-value.

use crate::error::{Error, Result};
use crate::protocol::student_t;

/// One one-switch ablation, compared on one metric: `with` is `base` with one method changed.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedComparison {
    /// What is compared, e.g. `"auto-mask: S1 -> S2"`; names the comparison in errors.
    pub name: String,
    /// The paper's difference `metric(with) - metric(base)`.
    pub paper: f64,
    /// Our paired differences `d_i = metric_i(with) - metric_i(base)`, one per seed `i`.
    pub differences: Vec<f64>,
}

impl PairedComparison {
    /// A comparison named `name` of the paper's difference `paper` with our `differences`.
    pub fn new(name: impl Into<String>, paper: f64, differences: Vec<f64>) -> Self {
        PairedComparison { name: name.into(), paper, differences }
    }

    /// Where errors about this comparison are reported.
    pub(crate) fn location(&self) -> String {
        format!("protocol: comparison `{}`", self.name)
    }
}

/// The sample statistics of one comparison's paired differences.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// The number of seeds.
    pub n: usize,
    /// The mean difference.
    pub mean: f64,
    /// The sample standard deviation (divisor `n - 1`); `None` when `n < 2`.
    pub sd: Option<f64>,
}

impl Summary {
    /// The degrees of freedom `n - 1` of the t statistic; `None` when `n < 2`.
    pub fn df(&self) -> Option<f64> {
        self.sd.map(|_| (self.n - 1) as f64)
    }

    /// The standard error of the mean, `sd / sqrt(n)`; `None` when `n < 2`.
    pub fn se(&self) -> Option<f64> {
        self.sd.map(|sd| sd / (self.n as f64).sqrt())
    }

    /// The one-sample t statistic of `H0: mean = 0`, `mean / se`; `None` when `n < 2`.
    ///
    /// When `se = 0` (all differences equal) it is 0 for a zero mean and infinite (with the
    /// mean's sign) otherwise: the limit of a vanishing spread.
    pub fn t_statistic(&self) -> Option<f64> {
        self.se().map(|se| {
            if se > 0.0 {
                self.mean / se
            } else if self.mean == 0.0 {
                0.0
            } else {
                self.mean.signum() * f64::INFINITY
            }
        })
    }

    /// The two-sided p-value of `H0: mean = 0` (Student's t, `n - 1` degrees of freedom);
    /// `None` when `n < 2`.
    pub fn p_value(&self) -> Option<f64> {
        Some(student_t::two_sided_p(self.t_statistic()?, self.df()?))
    }
}

/// The summary of a comparison's paired differences.
///
/// # Formula
/// ```text
/// mean = sum_i d_i / n
/// sd   = sqrt( sum_i (d_i - mean)^2 / (n - 1) )      (n >= 2; two passes, input order)
/// ```
///
/// # Errors
/// [`Error::Invalid`], naming the comparison, when there is no difference, when a
/// difference or the paper's value is not finite, or when the differences are so large that
/// their mean or variance overflows.
pub fn summarize(comparison: &PairedComparison) -> Result<Summary> {
    let location = || comparison.location();
    let d = &comparison.differences;
    if !comparison.paper.is_finite() {
        return Err(Error::invalid(
            location(),
            format!(
                "expected a finite paper difference (metric units), found {}",
                comparison.paper
            ),
        ));
    }
    if d.is_empty() {
        return Err(Error::invalid(
            location(),
            "expected at least one paired difference (one per seed), found none",
        ));
    }
    if let Some((i, value)) = d.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::invalid(
            location(),
            format!(
                "expected finite paired differences, found {value} at difference {} of {}",
                i + 1,
                d.len()
            ),
        ));
    }
    let n = d.len();
    let mean = d.iter().sum::<f64>() / n as f64;
    let sd = (n >= 2).then(|| {
        let squares: f64 = d.iter().map(|v| (v - mean) * (v - mean)).sum();
        (squares / (n - 1) as f64).sqrt()
    });
    if !mean.is_finite() || sd.is_some_and(|sd| !sd.is_finite()) {
        return Err(Error::invalid(
            location(),
            format!(
                "expected differences whose mean and standard deviation are finite, found a \
                 mean of {mean} and a standard deviation of {} (the differences are too large)",
                sd.unwrap_or(0.0)
            ),
        ));
    }
    Ok(Summary { n, mean, sd })
}
