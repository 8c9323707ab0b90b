//! Holm's step-down correction over a family of tests, with the level at which each
//! comparison's interval is drawn.

/// Whether a test rejects its null hypothesis after the family correction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Significance {
    /// Rejected by the step-down procedure.
    Significant,
    /// Not rejected: its own step failed, or an earlier step did.
    NotSignificant,
}

/// One test's place in Holm's procedure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HolmStep {
    /// The 0-based position in ascending p-value order (ties in input order).
    pub rank: usize,
    /// The level of this test and of its interval (see [`holm`]).
    pub level: f64,
    /// Holm's adjusted p-value.
    pub adjusted_p: f64,
    /// The outcome.
    pub significance: Significance,
}

/// Holm's step-down procedure at family-wise level `alpha`, in input order.
///
/// # Formula
/// ```text
/// order the m p-values: p_(0) <= p_(1) <= ... <= p_(m-1)   (ties: input order)
/// s        = the first rank j with p_(j) > alpha / (m - j)   (m if there is none)
/// reject     ranks j < s
/// level_j  = alpha / (m - min(j, s))
/// adjusted_(j) = min(1, max_{k <= j} (m - k) p_(k))         (reject <=> adjusted <= alpha)
/// ```
/// A rejected test has Holm's level of its own step. Every test from the stop on gets the
/// level of the step that stopped: their p-values are at least `p_(s) > level_s`, so an
/// interval drawn at `level_s` contains 0 for each of them, as it should for a test that is
/// not rejected. Levels lie between the Bonferroni level `alpha / m` and `alpha`.
///
/// # Panics
/// If `alpha` is not in (0, 1) or a p-value is not in [0, 1].
///
/// # Reference
/// Holm, S. (1979), A simple sequentially rejective multiple test procedure, *Scand. J.
/// Statist.* 6, 65-70. Adjusted p-values: Wright, S. P. (1992), Adjusted p-values for
/// simultaneous inference, *Biometrics* 48, 1005-1013.
pub fn holm(p_values: &[f64], alpha: f64) -> Vec<HolmStep> {
    holm_with(p_values, alpha, |index, level| p_values[index] <= level)
}

/// [`holm`] with the per-step test given by `rejects(index, level)`: the decision rule asks
/// whether the comparison's interval at `level` excludes 0, so that "significant" and
/// "interval excludes 0" are one fact. For a t test the two agree with `p <= level` up to
/// rounding; the order is by p-value either way.
pub(crate) fn holm_with(
    p_values: &[f64],
    alpha: f64,
    mut rejects: impl FnMut(usize, f64) -> bool,
) -> Vec<HolmStep> {
    assert!(alpha > 0.0 && alpha < 1.0, "holm: expected alpha in (0, 1), found {alpha}");
    if let Some(p) = p_values.iter().find(|p| !(0.0..=1.0).contains(*p)) {
        panic!("holm: expected p-values in [0, 1], found {p}");
    }
    let m = p_values.len();
    let mut order: Vec<usize> = (0..m).collect();
    // Stable: ties keep input order. total_cmp is a total order on the checked values.
    order.sort_by(|&i, &j| p_values[i].total_cmp(&p_values[j]));

    let mut steps = vec![
        HolmStep {
            rank: 0,
            level: alpha,
            adjusted_p: 1.0,
            significance: Significance::NotSignificant
        };
        m
    ];
    let mut stopped_at: Option<f64> = None;
    let mut running_max = 0.0_f64;
    for (rank, &index) in order.iter().enumerate() {
        let own_level = alpha / (m - rank) as f64;
        running_max = running_max.max((m - rank) as f64 * p_values[index]).min(1.0);
        let (level, significance) = match stopped_at {
            Some(level) => (level, Significance::NotSignificant),
            None if rejects(index, own_level) => (own_level, Significance::Significant),
            None => {
                stopped_at = Some(own_level);
                (own_level, Significance::NotSignificant)
            }
        };
        steps[index] = HolmStep { rank, level, adjusted_p: running_max, significance };
    }
    steps
}
