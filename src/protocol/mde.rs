//! The minimum detectable effect of a seed budget: per comparison, and over a family from a
//! pooled standard deviation.

use crate::error::{Error, Result};
use crate::protocol::decision::Params;
use crate::protocol::paired::Summary;
use crate::protocol::student_t;

/// The smallest true mean difference that a two-sided one-sample t test at `level`, on `n`
/// seeds with standard deviation `sd`, detects with probability `power`.
///
/// # Formula
/// ```text
/// mde = (t_{1 - level/2, n-1} + t_{power, n-1}) * sd / sqrt(n)
/// ```
/// The usual approximation of the t test's power (central t quantiles in place of the
/// noncentral t; the far tail ignored). It falls like `1 / sqrt(n)` times a factor that
/// itself falls to `z_{1 - level/2} + z_{power}` (2.80 at 0.05 and 0.8).
///
/// # Panics
/// If `n < 2`, `sd` is not finite and non-negative, `level` is not in (0, 1), or `power`
/// is not in (0, 1).
///
/// # Reference
/// Cohen, J. (1988), *Statistical Power Analysis for the Behavioral Sciences* (2nd ed.),
/// ch. 2 (the t test for means).
pub fn minimum_detectable_effect(sd: f64, n: usize, level: f64, power: f64) -> f64 {
    assert!(n >= 2, "minimum_detectable_effect: expected n >= 2 seeds, found {n}");
    assert!(
        sd.is_finite() && sd >= 0.0,
        "minimum_detectable_effect: expected a finite non-negative sd, found {sd}"
    );
    assert!(
        level > 0.0 && level < 1.0,
        "minimum_detectable_effect: expected a level in (0, 1), found {level}"
    );
    assert!(
        power > 0.0 && power < 1.0,
        "minimum_detectable_effect: expected a power in (0, 1), found {power}"
    );
    let df = (n - 1) as f64;
    let factor = student_t::critical_value(0.5 * level, df) + student_t::quantile(power, df);
    factor * sd / (n as f64).sqrt()
}

/// The pooled standard deviation of a family's differences, over the comparisons with at
/// least two seeds; `None` when there is none.
///
/// # Formula
/// ```text
/// sd_pooled = sqrt( sum_k (n_k - 1) sd_k^2 / sum_k (n_k - 1) )
/// ```
pub fn pooled_sd<'a>(summaries: impl IntoIterator<Item = &'a Summary>) -> Option<f64> {
    let (weighted, df) = summaries
        .into_iter()
        .filter_map(|s| s.sd.map(|sd| ((s.n - 1) as f64, sd)))
        .fold((0.0, 0.0), |(weighted, df), (k, sd)| (weighted + k * sd * sd, df + k));
    (df > 0.0).then(|| (weighted / df).sqrt())
}

/// The minimum detectable effect of any comparison of a family of `family_size`, at `n`
/// seeds, given a pooled standard deviation (from [`pooled_sd`] or a pilot).
///
/// # Formula
/// ```text
/// mde = (t_{1 - a'/2, n-1} + t_{power, n-1}) * sd_pooled / sqrt(n),   a' = alpha / m
/// ```
/// with `alpha` and `power` from `params` and `m = family_size`. `a'` is the Bonferroni
/// level, the level of Holm's first step and the smallest a comparison is ever tested at: an
/// effect this large is detected with probability at least `power` whatever its rank.
///
/// # Errors
/// [`Error::Invalid`] when `n < 2`, `family_size = 0`, `pooled_sd` is not finite and
/// non-negative, or `params` is out of range.
pub fn pooled_mde(pooled_sd: f64, n: usize, family_size: usize, params: &Params) -> Result<f64> {
    params.validate()?;
    let location = "protocol: pooled minimum detectable effect";
    if n < 2 {
        return Err(Error::invalid(location, format!("expected n >= 2 seeds, found {n}")));
    }
    if family_size == 0 {
        return Err(Error::invalid(
            location,
            "expected a family of at least one comparison, found 0",
        ));
    }
    if !(pooled_sd.is_finite() && pooled_sd >= 0.0) {
        return Err(Error::invalid(
            location,
            format!("expected a finite non-negative pooled sd, found {pooled_sd}"),
        ));
    }
    let level = params.alpha / family_size as f64;
    Ok(minimum_detectable_effect(pooled_sd, n, level, params.power))
}
