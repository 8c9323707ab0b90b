//! Student's t distribution: CDF, two-sided p-values and quantiles, from the regularized
//! incomplete beta function (no statistics dependency).
//!
//! Accuracy: better than 1e-8 in quantiles for degrees of freedom 1 to 1000 (the tests check
//! table values, the closed forms for 1, 2 and 4 degrees of freedom and the normal limit).

/// Relative change of a continued-fraction step below which Lentz's iteration stops.
const BETA_CF_EPS: f64 = 1e-16;
/// The most continued-fraction steps (convergence takes O(sqrt(max(a, b))) of them).
const BETA_CF_MAX_STEPS: usize = 10_000;
/// The floor Lentz's method substitutes for a zero denominator.
const LENTZ_TINY: f64 = 1e-300;
/// The most bisection steps of a quantile (the loop stops earlier, when the bracket cannot
/// shrink any more in f64).
const QUANTILE_MAX_STEPS: usize = 2_000;
/// `sqrt(2 pi)`.
const SQRT_TWO_PI: f64 = 2.506_628_274_631_000_5;
/// The shift of the Lanczos approximation in [`ln_gamma`] (671/128).
const LANCZOS_SHIFT: f64 = 5.242_187_5;
/// The leading term of its series.
#[allow(clippy::excessive_precision)] // as printed; the nearest f64 is meant
const LANCZOS_SERIES_START: f64 = 0.999_999_999_999_997_092;
/// Its 14 coefficients (Godfrey's, as printed in Numerical Recipes, 3rd ed., 6.1).
#[allow(clippy::excessive_precision)] // as printed; the nearest f64 is meant
const LANCZOS_COEFFICIENTS: [f64; 14] = [
    57.156_235_665_862_923_5,
    -59.597_960_355_475_491_2,
    14.136_097_974_741_747_1,
    -0.491_913_816_097_620_199,
    0.339_946_499_848_118_887e-4,
    0.465_236_289_270_485_756e-4,
    -0.983_744_753_048_795_646e-4,
    0.158_088_703_224_912_494e-3,
    -0.210_264_441_724_104_883e-3,
    0.217_439_618_115_212_643e-3,
    -0.164_318_106_536_763_890e-3,
    0.844_182_239_838_527_433e-4,
    -0.261_908_384_015_814_087e-4,
    0.368_991_826_595_316_234e-5,
];

/// The cumulative distribution function of Student's t with `df` degrees of freedom.
///
/// # Formula
/// ```text
/// x = df / (df + t^2)
/// P(T > |t|) = I_x(df/2, 1/2) / 2
/// F(t) = 1 - P(T > |t|)   for t >= 0,   P(T > |t|)   for t < 0
/// ```
/// `I_x(a, b)` is the regularized incomplete beta function.
///
/// # Panics
/// If `t` is NaN, or `df` is not finite and positive.
///
/// # Reference
/// Abramowitz & Stegun (1964) 26.7.1 and 26.5.27; Press et al., *Numerical Recipes* (3rd
/// ed.) 6.4 and 6.14.
pub fn cdf(t: f64, df: f64) -> f64 {
    let tail = upper_tail(t.abs(), df);
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The two-sided p-value of a t statistic: `P(|T| >= |t|)`.
///
/// # Formula
/// ```text
/// p = I_x(df/2, 1/2),   x = df / (df + t^2)
/// ```
/// Computed directly (not as `2 (1 - F(|t|))`), so small p-values keep their digits.
///
/// # Panics
/// If `t` is NaN, or `df` is not finite and positive.
pub fn two_sided_p(t: f64, df: f64) -> f64 {
    (2.0 * upper_tail(t.abs(), df)).min(1.0)
}

/// The quantile of Student's t: the `t` with `F(t) = p`.
///
/// # Formula
/// ```text
/// t_{p, df} = critical_value(1 - p, df)    for p >= 1/2
/// t_{p, df} = -critical_value(p, df)       for p < 1/2
/// ```
///
/// # Panics
/// If `p` is not in (0, 1), or `df` is not finite and positive.
pub fn quantile(p: f64, df: f64) -> f64 {
    assert!(p > 0.0 && p < 1.0, "student_t::quantile: expected p in (0, 1), found {p}");
    if p >= 0.5 { critical_value(1.0 - p, df) } else { -critical_value(p, df) }
}

/// The upper critical value of Student's t: the `t >= 0` with `P(T > t) = tail`.
///
/// Taking the tail probability itself (`level / 2` for a two-sided interval) avoids the
/// rounding of `1 - tail`.
///
/// # Formula
/// ```text
/// t = critical_value(tail, df)  <=>  I_x(df/2, 1/2) / 2 = tail,  x = df / (df + t^2)
/// ```
/// Solved by bisection on `[0, 2^k]` (the first power of two whose tail is below `tail`)
/// until the bracket stops shrinking in f64.
///
/// # Panics
/// If `tail` is not in (0, 1/2], or `df` is not finite and positive.
pub fn critical_value(tail: f64, df: f64) -> f64 {
    assert!(
        tail > 0.0 && tail <= 0.5,
        "student_t::critical_value: expected a tail probability in (0, 1/2], found {tail}"
    );
    check_df("critical_value", df);
    if tail == 0.5 {
        return 0.0;
    }
    let mut hi = 1.0_f64;
    while upper_tail(hi, df) > tail {
        hi *= 2.0;
    }
    let mut lo = 0.0_f64;
    for _ in 0..QUANTILE_MAX_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if upper_tail(mid, df) > tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `P(T > t)` for `t >= 0`.
fn upper_tail(t: f64, df: f64) -> f64 {
    assert!(!t.is_nan(), "student_t: expected a t statistic, found NaN");
    check_df("cdf", df);
    let t2 = t * t;
    if t2.is_infinite() {
        return 0.0;
    }
    // x and 1 - x, each computed without cancellation.
    let x = df / (df + t2);
    let y = t2 / (df + t2);
    0.5 * regularized_incomplete_beta(0.5 * df, 0.5, x, y)
}

fn check_df(function: &str, df: f64) {
    assert!(
        df.is_finite() && df > 0.0,
        "student_t::{function}: expected finite positive degrees of freedom, found {df}"
    );
}

/// `I_x(a, b)` for `a, b >= 1/2`, given both `x` and `y = 1 - x`.
///
/// # Formula
/// ```text
/// I_x(a, b) = x^a y^b / (a B(a, b)) * cf(a, b, x)        for x < (a + 1) / (a + b + 2)
///           = 1 - x^a y^b / (b B(a, b)) * cf(b, a, y)    otherwise
/// ```
/// `cf` is the continued fraction of Numerical Recipes (3rd ed.) eq. 6.4.5, evaluated with
/// the modified Lentz method.
fn regularized_incomplete_beta(a: f64, b: f64, x: f64, y: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if y <= 0.0 {
        return 1.0;
    }
    let ln_front = a * x.ln() + b * y.ln() + ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b);
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_continued_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_continued_fraction(b, a, y) / b
    }
}

/// The continued fraction of `I_x(a, b)` (Numerical Recipes `betacf`), by modified Lentz.
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    let floor = |v: f64| if v.abs() < LENTZ_TINY { LENTZ_TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / floor(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=BETA_CF_MAX_STEPS {
        let m = m as f64;
        let m2 = 2.0 * m;
        let even = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / floor(1.0 + even * d);
        c = floor(1.0 + even / c);
        h *= d * c;
        let odd = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / floor(1.0 + odd * d);
        c = floor(1.0 + odd / c);
        let step = d * c;
        h *= step;
        if (step - 1.0).abs() < BETA_CF_EPS {
            break;
        }
    }
    h
}

/// `ln Gamma(x)` for `x > 0`, by the Lanczos approximation of Numerical Recipes (3rd ed.)
/// `gammln`: full f64 precision (relative error about 1e-15).
///
/// # Formula
/// ```text
/// Gamma(x) = sqrt(2 pi) / x * (x + s)^(x + 1/2) e^-(x + s) * (c_0 + sum_{k=1..14} c_k / (x + k))
/// s = 671/128
/// ```
fn ln_gamma(x: f64) -> f64 {
    debug_assert!(x > 0.0, "ln_gamma: expected x > 0, found {x}");
    let shifted = x + LANCZOS_SHIFT;
    let series = LANCZOS_COEFFICIENTS
        .iter()
        .enumerate()
        .fold(LANCZOS_SERIES_START, |sum, (k, c)| sum + c / (x + (k + 1) as f64));
    (x + 0.5) * shifted.ln() - shifted + (SQRT_TWO_PI * series / x).ln()
}
