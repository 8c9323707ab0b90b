//! The statistical protocol: Student's t against tables and closed forms, the verdict rule
//! on made-up differences, Holm's correction, the minimum detectable effect, bad input.
//!
//! Expected numbers come from printed t tables (R's `qt`, 9 decimals), the closed forms of
//! the t distribution for 1, 2 and 4 degrees of freedom, the Cornish-Fisher expansion, or
//! the stated formula evaluated by hand on the data; never from this code's output.

use std::f64::consts::PI;

use monodepth_repro::protocol::*;

/// Table values carry 9 decimals.
const TABLE_TOL: f64 = 1e-8;
/// Closed forms and sample statistics computed in f64.
const FORMULA_TOL: f64 = 1e-12;
/// The equivalence margin of these examples, in abs_rel.
const MARGIN: f64 = 0.005;

// `z_{0.975}` and `z_{0.8}` of the standard normal.
const Z_975: f64 = 1.959_963_984_540_054;
const Z_80: f64 = 0.841_621_233_572_914_2;

// t table: `t_{p, df}` as `T_<p>_<df>`.
const T_975_1: f64 = 12.706204736;
const T_975_2: f64 = 4.302652730;
const T_975_4: f64 = 2.776445105;
const T_975_10: f64 = 2.228138852;
const T_80_4: f64 = 0.940964577;
const T_995_3: f64 = 5.840909310;

/// Five seeds, mean -0.010, sum of squared deviations 1e-5: sd^2 = 2.5e-6, se^2 = 5e-7.
const CLEAR_DECREASE: [f64; 5] = [-0.010, -0.012, -0.008, -0.011, -0.009];
/// Five seeds, mean 0, sum of squares 2.5e-6: sd^2 = 6.25e-7, se^2 = 1.25e-7.
const NARROW_AROUND_ZERO: [f64; 5] = [0.001, -0.001, 0.0005, -0.0005, 0.0];
/// Five seeds, mean 0, sum of squares 1.15e-3: sd^2 = 2.875e-4, se^2 = 5.75e-5.
const WIDE_AROUND_ZERO: [f64; 5] = [0.02, -0.015, 0.01, -0.02, 0.005];
/// Five seeds, mean -0.010, sum of squares 2.5e-4: sd^2 = 6.25e-5, se^2 = 1.25e-5, so
/// t = -0.010 / sqrt(1.25e-5) = -2 sqrt(2), between t_{0.975,4} and t_{0.9875,4}.
const BORDERLINE_DECREASE: [f64; 5] = [-0.010, -0.020, 0.000, -0.015, -0.005];

fn close(found: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        (found - expected).abs() <= tol * expected.abs().max(1.0),
        "{what}: expected {expected}, found {found} (tol {tol})"
    );
}

fn comparison(name: &str, paper: f64, differences: &[f64]) -> PairedComparison {
    PairedComparison::new(name, paper, differences.to_vec())
}

fn decide_one(paper: f64, differences: &[f64]) -> Decision {
    let mut decisions =
        decide(&[comparison("auto-mask: S1 -> S2", paper, differences)], &params()).unwrap();
    decisions.pop().unwrap()
}

fn params() -> Params {
    Params::with_margin(MARGIN)
}

fn test_of(decision: &Decision) -> Test {
    decision.test.unwrap_or_else(|| panic!("{}: expected a test", decision.name))
}

/// The t CDF for 4 degrees of freedom: `1/2 + t (t^2 + 6) / (2 (t^2 + 4)^{3/2})`.
fn cdf_df4(t: f64) -> f64 {
    0.5 + t * (t * t + 6.0) / (2.0 * (t * t + 4.0).powf(1.5))
}

/// The t quantile for 2 degrees of freedom: `(2p - 1) / sqrt(2 p (1 - p))`.
fn quantile_df2(p: f64) -> f64 {
    (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt()
}

// ---------------------------------------------------------------- Student's t

#[test]
fn t_quantiles_match_the_table() {
    let table = [
        (0.975, 1.0, T_975_1),
        (0.975, 2.0, T_975_2),
        (0.975, 4.0, T_975_4),
        (0.975, 10.0, T_975_10),
        (0.8, 4.0, T_80_4),
        (0.995, 3.0, T_995_3),
    ];
    for (p, df, expected) in table {
        close(student_t::quantile(p, df), expected, TABLE_TOL, &format!("t_{{{p}, {df}}}"));
        close(student_t::quantile(1.0 - p, df), -expected, TABLE_TOL, &format!("t_{{1-{p}}}"));
        close(
            student_t::critical_value(1.0 - p, df),
            expected,
            TABLE_TOL,
            &format!("critical value {df}"),
        );
    }
    assert_eq!(student_t::quantile(0.5, 7.0), 0.0);
}

#[test]
fn t_quantiles_match_the_closed_forms_for_1_2_and_4_degrees_of_freedom() {
    for p in [0.01, 0.3, 0.6, 0.8, 0.9, 0.975, 0.995, 0.9999] {
        // df 1 (Cauchy): tan(pi (p - 1/2)).
        let cauchy = (PI * (p - 0.5)).tan();
        close(student_t::quantile(p, 1.0), cauchy, 1e-10, &format!("df 1, p {p}"));
        close(student_t::quantile(p, 2.0), quantile_df2(p), 1e-10, &format!("df 2, p {p}"));
        // df 4: 2 sign(p - 1/2) sqrt(q - 1), q = cos(acos(sqrt(a)) / 3) / sqrt(a), a = 4p(1-p).
        let a = 4.0 * p * (1.0 - p);
        let q = (a.sqrt().acos() / 3.0).cos() / a.sqrt();
        let df4 = (p - 0.5).signum() * 2.0 * (q - 1.0).sqrt();
        close(student_t::quantile(p, 4.0), df4, 1e-10, &format!("df 4, p {p}"));
    }
}

#[test]
fn t_cdf_and_p_values_match_the_closed_forms() {
    for t in [-30.0, -3.0, -1.0, -0.25, 0.0, 0.1, 0.5, 2.0, 2.0 * 2f64.sqrt(), 7.5, 100.0] {
        close(student_t::cdf(t, 1.0), 0.5 + t.atan() / PI, FORMULA_TOL, &format!("df 1, t {t}"));
        let df2 = 0.5 + t / (2.0 * (2.0 + t * t).sqrt());
        close(student_t::cdf(t, 2.0), df2, FORMULA_TOL, &format!("df 2, t {t}"));
        close(student_t::cdf(t, 4.0), cdf_df4(t), FORMULA_TOL, &format!("df 4, t {t}"));
        let p = 2.0 * (1.0 - cdf_df4(t.abs()));
        close(student_t::two_sided_p(t, 4.0), p, 1e-10, &format!("p, df 4, t {t}"));
    }
    // A small p-value keeps its digits: df 1, t = 1e6, p = 1 - 2 atan(t) / pi = 2 atan(1/t) / pi.
    let p = student_t::two_sided_p(1e6, 1.0);
    close(p, 2.0 * (1e-6f64).atan() / PI, 1e-10, "p at t = 1e6");
}

#[test]
fn t_quantiles_approach_the_normal_limit() {
    // Cornish-Fisher (Abramowitz & Stegun 26.7.5), four terms; the omitted rest is below
    // 1e-9 at df 100 and 1e-14 at df 1000 (checked once with mpmath at 40 digits).
    let cornish_fisher = |x: f64, df: f64| {
        let g1 = (x.powi(3) + x) / 4.0;
        let g2 = (5.0 * x.powi(5) + 16.0 * x.powi(3) + 3.0 * x) / 96.0;
        let g3 = (3.0 * x.powi(7) + 19.0 * x.powi(5) + 17.0 * x.powi(3) - 15.0 * x) / 384.0;
        let g4 = (79.0 * x.powi(9) + 776.0 * x.powi(7) + 1482.0 * x.powi(5)
            - 1920.0 * x.powi(3)
            - 945.0 * x)
            / 92160.0;
        x + g1 / df + g2 / df.powi(2) + g3 / df.powi(3) + g4 / df.powi(4)
    };
    for (p, z) in [(0.975, Z_975), (0.8, Z_80)] {
        close(student_t::quantile(p, 100.0), cornish_fisher(z, 100.0), 2e-9, "df 100");
        close(student_t::quantile(p, 1000.0), cornish_fisher(z, 1000.0), 1e-10, "df 1000");
        let far = student_t::quantile(p, 1e6);
        close(far, cornish_fisher(z, 1e6), 1e-8, "df 1e6");
        assert!(far > z && far - z < 3e-6, "df 1e6: {far} against z = {z}");
    }
}

#[test]
fn t_quantile_inverts_the_cdf_for_df_1_to_1000() {
    for df in [1.0, 2.0, 3.0, 5.0, 10.0, 30.0, 100.0, 300.0, 1000.0] {
        for p in [1e-6, 0.001, 0.025, 0.2, 0.45, 0.5001, 0.8, 0.9, 0.975, 0.9975] {
            let t = student_t::quantile(p, df);
            close(student_t::cdf(t, df), p, 1e-12, &format!("F(t_p), df {df}, p {p}"));
            let mirrored = student_t::quantile(1.0 - p, df);
            close(mirrored, -t, 1e-9, &format!("symmetry, df {df}, p {p}"));
        }
    }
}

// ---------------------------------------------------------------- summary and verdicts

#[test]
fn summary_matches_the_hand_formulas() {
    let summary = summarize(&comparison("c", -0.007, &CLEAR_DECREASE)).unwrap();
    assert_eq!(summary.n, 5);
    close(summary.mean, -0.010, FORMULA_TOL, "mean");
    close(summary.sd.unwrap(), 2.5e-6f64.sqrt(), FORMULA_TOL, "sd");
    close(summary.se().unwrap(), 5e-7f64.sqrt(), FORMULA_TOL, "se");
    close(summary.t_statistic().unwrap(), -0.010 / 5e-7f64.sqrt(), 1e-10, "t");
    assert_eq!(summary.df(), Some(4.0));

    let one = summarize(&comparison("c", 0.0, &[0.003])).unwrap();
    assert_eq!((one.n, one.mean, one.sd, one.se(), one.p_value()), (1, 0.003, None, None, None));
}

#[test]
fn interval_excluding_zero_on_the_papers_side_agrees() {
    let decision = decide_one(-0.007, &CLEAR_DECREASE);
    let test = test_of(&decision);
    // Family of one: level alpha = 0.05; mean ± t_{0.975,4} se.
    assert_eq!(test.holm.level, 0.05);
    let half = T_975_4 * 5e-7f64.sqrt();
    close(test.interval.lower, -0.010 - half, TABLE_TOL, "lower");
    close(test.interval.upper, -0.010 + half, TABLE_TOL, "upper");
    assert_eq!(test.holm.significance, Significance::Significant);
    assert_eq!((decision.reason, decision.verdict()), (Reason::SameDirection, Verdict::Agrees));
}

#[test]
fn interval_excluding_zero_on_the_other_side_disagrees() {
    let decision = decide_one(0.006, &CLEAR_DECREASE);
    assert!(test_of(&decision).interval.upper < 0.0);
    assert_eq!(decision.reason, Reason::OppositeDirection);
    assert_eq!(decision.verdict(), Verdict::Disagrees);
}

#[test]
fn no_change_paper_with_an_equivalence_interval_agrees() {
    // mean 0 ± t_{0.975,4} sqrt(1.25e-7) = ± 0.000982, inside (-0.005, 0.005).
    let decision = decide_one(0.001, &NARROW_AROUND_ZERO);
    let test = test_of(&decision);
    close(test.interval.upper, T_975_4 * 1.25e-7f64.sqrt(), TABLE_TOL, "upper");
    assert!(test.interval.within_margin(MARGIN));
    assert_eq!((decision.reason, decision.verdict()), (Reason::Equivalent, Verdict::Agrees));
}

#[test]
fn paper_effect_ruled_out_by_a_narrow_interval_around_zero_disagrees() {
    let paper = -0.008;
    let decision = decide_one(paper, &NARROW_AROUND_ZERO);
    let test = test_of(&decision);
    assert!(test.interval.contains(0.0) && !test.interval.contains(paper));
    assert!(test.interval.within_margin(MARGIN));
    assert_eq!(decision.reason, Reason::PaperEffectRuledOut);
    assert_eq!(decision.verdict(), Verdict::Disagrees);
}

#[test]
fn wide_interval_is_unresolved() {
    // ± t_{0.975,4} sqrt(5.75e-5) = ± 0.0211: contains 0 and reaches past the margin.
    for paper in [-0.007, 0.0, 0.007] {
        let decision = decide_one(paper, &WIDE_AROUND_ZERO);
        close(test_of(&decision).interval.upper, T_975_4 * 5.75e-5f64.sqrt(), TABLE_TOL, "hi");
        assert_eq!(decision.reason, Reason::Inconclusive, "paper {paper}");
        assert_eq!(decision.verdict(), Verdict::Unresolved);
    }
}

#[test]
fn no_change_paper_against_a_significant_effect() {
    // [-0.0120, -0.0080]: wholly below -margin.
    let beyond = decide_one(0.0, &CLEAR_DECREASE);
    assert_eq!((beyond.reason, beyond.verdict()), (Reason::EffectBeyondMargin, Verdict::Disagrees));
    // The same spread around -0.005: [-0.0070, -0.0030] excludes 0 but straddles -margin.
    let shifted: Vec<f64> = CLEAR_DECREASE.iter().map(|d| d + 0.005).collect();
    let unclear = decide_one(0.0, &shifted);
    let test = test_of(&unclear);
    assert!(test.interval.upper < 0.0 && test.interval.contains(-MARGIN));
    assert_eq!(unclear.reason, Reason::EffectSizeUnclear);
    assert_eq!(unclear.verdict(), Verdict::Unresolved);
}

#[test]
fn one_seed_is_unresolved_and_not_counted_in_the_family() {
    let family =
        [comparison("one seed", -0.007, &[-0.010]), comparison("five", -0.007, &CLEAR_DECREASE)];
    let decisions = decide(&family, &params()).unwrap();
    assert_eq!(decisions[0].test, None);
    assert_eq!(decisions[0].reason, Reason::TooFewSeeds);
    assert_eq!(decisions[0].verdict(), Verdict::Unresolved);
    // m = 1: the other comparison is tested at alpha itself.
    assert_eq!(test_of(&decisions[1]).holm.level, 0.05);
}

#[test]
fn classify_covers_every_branch() {
    let at = |lower, upper| Some(Interval { lower, upper });
    let table = [
        (None, -0.007, Reason::TooFewSeeds),
        (at(-0.012, -0.008), -0.007, Reason::SameDirection),
        (at(0.001, 0.002), 0.005, Reason::SameDirection),
        (at(-0.012, -0.008), 0.006, Reason::OppositeDirection),
        (at(-0.012, -0.0051), 0.0, Reason::EffectBeyondMargin),
        (at(0.0051, 0.009), -0.004, Reason::EffectBeyondMargin),
        (at(-0.012, -0.005), 0.0, Reason::EffectSizeUnclear),
        (at(0.001, 0.002), 0.0049, Reason::EffectSizeUnclear),
        (at(-0.0049, 0.0049), 0.0049, Reason::Equivalent),
        (at(-0.001, 0.001), 0.005, Reason::PaperEffectRuledOut),
        (at(-0.001, 0.001), -0.02, Reason::PaperEffectRuledOut),
        (at(-0.001, 0.005), 0.0, Reason::Inconclusive),
        (at(-0.02, 0.02), 0.01, Reason::Inconclusive),
        (at(0.0, 0.0), 0.0, Reason::Equivalent),
    ];
    for (interval, paper, expected) in table {
        assert_eq!(classify(interval, paper, MARGIN), expected, "{interval:?}, paper {paper}");
    }
}

// ---------------------------------------------------------------- Holm

#[test]
fn holm_on_p_values_matches_hand_computation() {
    // Order: 0.005 (3), 0.01 (0), 0.03 (2), 0.04 (1); m = 4, alpha = 0.05.
    // Step levels 0.0125, 0.01667, 0.025 (0.03 > 0.025: stop), then the stop's 0.025.
    // Adjusted: 4(0.005) = 0.02, max(0.02, 3(0.01)) = 0.03, max(0.03, 2(0.03)) = 0.06, 0.06.
    let steps = holm(&[0.01, 0.04, 0.03, 0.005], 0.05);
    let expected = [
        (1, 0.05 / 3.0, 0.03, Significance::Significant),
        (3, 0.05 / 2.0, 0.06, Significance::NotSignificant),
        (2, 0.05 / 2.0, 0.06, Significance::NotSignificant),
        (0, 0.05 / 4.0, 0.02, Significance::Significant),
    ];
    for (step, (rank, level, adjusted, significance)) in steps.iter().zip(expected) {
        assert_eq!((step.rank, step.significance), (rank, significance));
        close(step.level, level, FORMULA_TOL, "level");
        close(step.adjusted_p, adjusted, FORMULA_TOL, "adjusted p");
    }
    // Ties keep input order.
    let tied = holm(&[0.03, 0.03], 0.05);
    assert_eq!((tied[0].rank, tied[1].rank), (0, 1));
    assert_eq!(tied[1].level, 0.025, "after the stop: the stop's level");
}

#[test]
fn holm_correction_flips_a_lone_significant_comparison_to_unresolved() {
    // p = 2 (1 - F_4(2 sqrt 2)) = 0.0474: significant alone at 0.05, not at alpha / 2.
    let p = 2.0 * (1.0 - cdf_df4(2.0 * 2f64.sqrt()));
    assert!(p > 0.025 && p < 0.05, "{p}");
    let borderline = comparison("auto-mask: S1 -> S2", -0.007, &BORDERLINE_DECREASE);

    let alone = decide(std::slice::from_ref(&borderline), &params()).unwrap();
    let test = test_of(&alone[0]);
    close(test.p_value, p, 1e-10, "p");
    assert_eq!(test.holm.significance, Significance::Significant);
    assert_eq!(alone[0].verdict(), Verdict::Agrees);

    // With a second, null comparison (p = 1): m = 2, the borderline one comes first and is
    // tested at 0.025, where mean ± t_{0.9875,4} se contains 0 (t_{0.9875,4} = 3.4954 > 2.83).
    let family = [borderline, comparison("brightness: S1 -> S3", 0.0, &WIDE_AROUND_ZERO)];
    let decisions = decide(&family, &params()).unwrap();
    let test = test_of(&decisions[0]);
    assert_eq!((test.holm.rank, test.holm.level), (0, 0.025));
    close(test.holm.adjusted_p, 2.0 * p, 1e-10, "adjusted p");
    assert_eq!(test.holm.significance, Significance::NotSignificant);
    assert!(test.interval.contains(0.0));
    assert_eq!(
        (decisions[0].reason, decisions[0].verdict()),
        (Reason::Inconclusive, Verdict::Unresolved)
    );
    // The step-down stopped at rank 0: the null comparison keeps that level.
    assert_eq!(test_of(&decisions[1]).holm.level, 0.025);
}

#[test]
fn holm_step_down_keeps_two_significant_where_bonferroni_keeps_one() {
    // CLEAR_DECREASE: t = -14.1, p = 1.5e-4 < 0.025 (rank 0); then the borderline one is
    // tested at 0.05, where p = 0.0474 passes. Bonferroni (0.025 for both) would not pass it.
    let family = [
        comparison("auto-mask: S1 -> S2", -0.007, &BORDERLINE_DECREASE),
        comparison("auto-mask: L1 -> L2", -0.009, &CLEAR_DECREASE),
    ];
    let decisions = decide(&family, &params()).unwrap();
    let (borderline, clear) = (test_of(&decisions[0]), test_of(&decisions[1]));
    assert_eq!((clear.holm.rank, clear.holm.level), (0, 0.025));
    assert_eq!((borderline.holm.rank, borderline.holm.level), (1, 0.05));
    for decision in &decisions {
        assert_eq!(test_of(decision).holm.significance, Significance::Significant);
        assert_eq!(decision.verdict(), Verdict::Agrees, "{}", decision.name);
    }
    let half = T_975_4 * 1.25e-5f64.sqrt();
    close(borderline.interval.upper, -0.010 + half, TABLE_TOL, "upper at 0.05");
    assert!(borderline.interval.upper < 0.0);
    assert!(interval(&decisions[0].summary, 0.025).contains(0.0), "Bonferroni would keep 0");
}

#[test]
fn holm_intervals_exclude_zero_exactly_when_rejected() {
    let shifted = |shift: f64| -> Vec<f64> { CLEAR_DECREASE.iter().map(|d| d + shift).collect() };
    let family: Vec<PairedComparison> = [0.0, 0.004, 0.007, 0.008, 0.0085, 0.009, 0.012]
        .iter()
        .enumerate()
        .map(|(i, &shift)| comparison(&format!("c{i}"), -0.007, &shifted(shift)))
        .collect();
    let decisions = decide(&family, &params()).unwrap();
    let mut levels = Vec::new();
    for decision in &decisions {
        let test = test_of(decision);
        let significant = test.holm.significance == Significance::Significant;
        assert_eq!(significant, !test.interval.contains(0.0), "{}", decision.name);
        assert_eq!(significant, test.holm.adjusted_p <= 0.05, "{}", decision.name);
        assert!(test.holm.level >= 0.05 / 7.0 && test.holm.level <= 0.05);
        levels.push((test.holm.rank, test.holm.level));
    }
    // Levels never fall along Holm's order.
    levels.sort_by_key(|level| level.0);
    assert!(levels.windows(2).all(|w| w[0].1 <= w[1].1), "{levels:?}");
    assert!(decisions.iter().any(|d| test_of(d).holm.significance == Significance::Significant));
    assert!(decisions.iter().any(|d| test_of(d).holm.significance != Significance::Significant));
}

#[test]
fn decisions_come_in_input_order_and_permute_with_the_input() {
    let family = vec![
        comparison("b", -0.007, &BORDERLINE_DECREASE),
        comparison("a", -0.009, &CLEAR_DECREASE),
        comparison("c", 0.0, &NARROW_AROUND_ZERO),
        comparison("d", 0.0, &[0.001]),
    ];
    let decisions = decide(&family, &params()).unwrap();
    let names: Vec<&str> = decisions.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["b", "a", "c", "d"]);
    let reversed: Vec<PairedComparison> = family.iter().rev().cloned().collect();
    let mut again = decide(&reversed, &params()).unwrap();
    again.reverse();
    assert_eq!(again, decisions);
}

// ---------------------------------------------------------------- minimum detectable effect

#[test]
fn mde_matches_the_formula_with_table_quantiles() {
    // (t_{0.975,4} + t_{0.8,4}) sd / sqrt(5).
    let expected = (T_975_4 + T_80_4) * 0.01 / 5f64.sqrt();
    close(minimum_detectable_effect(0.01, 5, 0.05, 0.8), expected, TABLE_TOL, "mde");
    let decision = decide_one(-0.007, &CLEAR_DECREASE);
    let expected = (T_975_4 + T_80_4) * 2.5e-6f64.sqrt() / 5f64.sqrt();
    close(test_of(&decision).mde, expected, TABLE_TOL, "mde of a decision");
}

#[test]
fn mde_falls_as_one_over_sqrt_n() {
    let sd = 0.01;
    let mut previous = f64::INFINITY;
    for n in [2, 3, 5, 10, 30, 100, 1000] {
        let mde = minimum_detectable_effect(sd, n, 0.05, 0.8);
        let df = (n - 1) as f64;
        let factor = student_t::quantile(0.975, df) + student_t::quantile(0.8, df);
        close(mde * (n as f64).sqrt() / sd, factor, FORMULA_TOL, &format!("n {n}"));
        // The factor itself falls (to z_{0.975} + z_{0.8}), so the MDE falls at least as
        // fast as 1 / sqrt(n).
        assert!(mde * (n as f64).sqrt() < previous, "n {n}");
        assert!(factor > Z_975 + Z_80);
        previous = mde * (n as f64).sqrt();
    }
    let limit = minimum_detectable_effect(sd, 1000, 0.05, 0.8) * 1000f64.sqrt() / sd;
    assert!((limit - (Z_975 + Z_80)).abs() < 3e-3, "{limit}");
    let ratio = minimum_detectable_effect(sd, 4000, 0.05, 0.8)
        / minimum_detectable_effect(sd, 1000, 0.05, 0.8);
    assert!((ratio - 0.5).abs() < 1e-3, "quadrupling n halves the MDE: {ratio}");
}

#[test]
fn pooled_mde_uses_the_pooled_sd_and_the_bonferroni_level() {
    let summaries = [
        Summary { n: 3, mean: 0.0, sd: Some(0.002) },
        Summary { n: 5, mean: 0.0, sd: Some(0.001) },
        Summary { n: 1, mean: 0.0, sd: None },
    ];
    // sqrt((2 (0.002)^2 + 4 (0.001)^2) / 6) = sqrt(2e-6); the n = 1 summary has no weight.
    let pooled = pooled_sd(&summaries).unwrap();
    close(pooled, 2e-6f64.sqrt(), FORMULA_TOL, "pooled sd");
    assert_eq!(pooled_sd(&summaries[2..]), None);

    // Family of 2 at 3 seeds: (t_{1 - 0.025/2, 2} + t_{0.8, 2}) sd / sqrt(3), df-2 closed form.
    let mde = pooled_mde(pooled, 3, 2, &params()).unwrap();
    let expected = (quantile_df2(1.0 - 0.025 / 2.0) + quantile_df2(0.8)) * pooled / 3f64.sqrt();
    close(mde, expected, 1e-10, "pooled mde");

    let error = pooled_mde(pooled, 1, 2, &params()).unwrap_err().to_string();
    assert!(error.contains("n >= 2") && error.contains("found 1"), "{error}");
}

// ---------------------------------------------------------------- bad input

#[test]
fn bad_input_is_an_error_naming_the_comparison() {
    let cases: [(PairedComparison, &str); 4] = [
        (comparison("auto-mask: S1 -> S2", -0.007, &[]), "found none"),
        (
            comparison("DW-SSIM: S2 -> S4", -0.007, &[0.001, f64::NAN, 0.002]),
            "NaN at difference 2 of 3",
        ),
        (comparison("uncertainty: M0 -> M2", -0.007, &[f64::INFINITY]), "inf at difference 1 of 1"),
        (comparison("motion map: M1 -> M3", f64::NAN, &[0.001, 0.002]), "finite paper difference"),
    ];
    for (bad, expected) in cases {
        let family = [comparison("fine", -0.007, &CLEAR_DECREASE), bad.clone()];
        let error = decide(&family, &params()).unwrap_err();
        assert_eq!(error.exit_code(), monodepth_repro::error::EXIT_BAD_INPUT);
        let message = error.to_string();
        assert!(message.contains(&format!("`{}`", bad.name)), "{message}");
        assert!(message.contains(expected), "{message}");
        assert!(message.contains("expected"), "{message}");
    }

    let twice = [comparison("x", 0.0, &[0.1, 0.2]), comparison("x", 0.0, &[0.1, 0.2])];
    let message = decide(&twice, &params()).unwrap_err().to_string();
    assert!(message.contains("`x`") && message.contains("positions 1 and 2"), "{message}");

    for (bad, expected) in [
        (Params { alpha: 1.5, ..params() }, "alpha in (0, 1), found 1.5"),
        (Params::with_margin(0.0), "positive equivalence margin (metric units), found 0"),
        (Params { power: f64::NAN, ..params() }, "power in (0, 1), found NaN"),
    ] {
        let message = decide(&[], &bad).unwrap_err().to_string();
        assert!(message.contains(expected), "{message}");
    }
    assert_eq!(decide(&[], &params()).unwrap(), Vec::new());
}
