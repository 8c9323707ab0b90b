//! The reproduction's statistical protocol: does a paper's one-switch ablation (e.g.
//! "auto-mask: S1 -> S2" on abs_rel, lower is better) reproduce over our seeds?
//!
//! # The protocol in words
//! 1. A comparison pairs the paper's difference `paper = metric(with) - metric(base)` with
//!    our differences `d_i = metric_i(with) - metric_i(base)`, one per seed `i = 1..n`
//!    (both rows trained on the same seed): [`PairedComparison`].
//! 2. Each comparison is summarised by n, mean, sample sd (divisor `n - 1`), standard error
//!    `sd / sqrt(n)`, and the one-sample t test of `H0: mean = 0`: [`summarize`].
//! 3. The comparisons decided together form a family; Holm's step-down procedure at
//!    family-wise `alpha` (default [`FAMILY_ALPHA`] = 0.05) orders them by p-value and gives
//!    each a level: `alpha / (m - rank)` while the steps reject, and from the first step that
//!    does not reject on, that step's level ([`holm()`]). Each comparison's two-sided interval
//!    `mean ± t_{1 - level/2, n-1} se` is drawn at its level, so it excludes 0 exactly when
//!    Holm rejects: [`decide`].
//! 4. The paper's difference counts as "no change" when `|paper| < margin`, an equivalence
//!    margin in metric units (e.g. 0.005). Our interval against 0, the margin and the
//!    paper's value gives the verdict [`Verdict::Agrees`], [`Verdict::Disagrees`] or
//!    [`Verdict::Unresolved`], with the [`Reason`]: [`classify`].
//! 5. The minimum detectable effect says what effect the seed budget could have detected
//!    with power [`MDE_POWER`] = 0.8 at the comparison's level
//!    ([`minimum_detectable_effect`]); [`pooled_mde`] gives it for a whole family from a
//!    pooled sd ([`pooled_sd`]), for planning the number of seeds.
//!
//! Everything here is pure and deterministic: no hash-map order reaches an output, results
//! come in input order, ties in p-value are broken by input order. Student's t comes from
//! our own regularized incomplete beta function ([`student_t`]): no statistics dependency.
//!
//! # Modules
//! | module | responsibility |
//! |---|---|
//! | [`student_t`] | t CDF, two-sided p-values, quantiles and critical values |
//! | [`paired`] | a comparison's input and its summary statistics |
//! | [`holm`](mod@holm) | Holm's step-down: ranks, levels, adjusted p-values |
//! | [`verdict`] | intervals, verdicts, reasons: the decision rule |
//! | [`mde`] | minimum detectable effect, pooled sd and pooled MDE |
//! | [`decision`] | a family decided together: parameters, tests, decisions |

pub mod decision;
pub mod holm;
pub mod mde;
pub mod paired;
pub mod student_t;
pub mod verdict;

pub use decision::{Decision, FAMILY_ALPHA, MDE_POWER, Params, Test, decide, interval};
pub use holm::{HolmStep, Significance, holm};
pub use mde::{minimum_detectable_effect, pooled_mde, pooled_sd};
pub use paired::{PairedComparison, Summary, summarize};
pub use verdict::{Interval, Reason, Verdict, classify};
