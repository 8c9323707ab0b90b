//! The verdict rule: our interval and the paper's difference, read against the equivalence
//! margin.

/// A closed confidence interval `[lower, upper]` for the mean difference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The lower end.
    pub lower: f64,
    /// The upper end.
    pub upper: f64,
}

impl Interval {
    /// Whether `value` lies in `[lower, upper]`.
    pub fn contains(&self, value: f64) -> bool {
        self.lower <= value && value <= self.upper
    }

    /// Whether the interval lies strictly inside `(-margin, margin)` (equivalence).
    pub fn within_margin(&self, margin: f64) -> bool {
        -margin < self.lower && self.upper < margin
    }

    /// Whether the interval is disjoint from `[-margin, margin]`.
    pub fn beyond_margin(&self, margin: f64) -> bool {
        self.lower > margin || self.upper < -margin
    }
}

/// Whether our runs reproduce the paper's finding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Our interval supports what the paper reports.
    Agrees,
    /// Our interval rules out what the paper reports.
    Disagrees,
    /// Our seeds do not settle it either way.
    Unresolved,
}

impl Verdict {
    /// The verdict as the report prints it: `agrees`, `disagrees`, `unresolved`.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Disagrees => "disagrees",
            Verdict::Unresolved => "unresolved",
        }
    }
}

/// Why a comparison got its verdict: the branch of [`classify`] taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// Fewer than two seeds: no standard deviation, no interval.
    TooFewSeeds,
    /// Our interval excludes 0 on the side of the paper's effect.
    SameDirection,
    /// Our interval excludes 0 on the other side of the paper's effect.
    OppositeDirection,
    /// The paper reports no change; our interval excludes 0 and lies wholly outside
    /// `[-margin, margin]`.
    EffectBeyondMargin,
    /// The paper reports no change; our interval excludes 0 but reaches into
    /// `[-margin, margin]`: we see an effect, of undetermined size.
    EffectSizeUnclear,
    /// The paper reports no change; our interval contains 0 and lies inside
    /// `(-margin, margin)`.
    Equivalent,
    /// The paper reports an effect; our interval contains 0, lies inside `(-margin, margin)`
    /// and therefore excludes the paper's difference.
    PaperEffectRuledOut,
    /// Our interval contains 0 and reaches outside `(-margin, margin)`.
    Inconclusive,
}

impl Reason {
    /// The reason in words, as the report prints it.
    pub fn words(self) -> &'static str {
        match self {
            Reason::TooFewSeeds => "fewer than two seeds",
            Reason::SameDirection => "an effect in the paper's direction",
            Reason::OppositeDirection => "an effect against the paper's direction",
            Reason::EffectBeyondMargin => "an effect beyond the margin where the paper sees none",
            Reason::EffectSizeUnclear => "an effect of unclear size where the paper sees none",
            Reason::Equivalent => "no change beyond the margin, as the paper",
            Reason::PaperEffectRuledOut => {
                "no change beyond the margin: the paper's effect ruled out"
            }
            Reason::Inconclusive => "the interval holds both 0 and effects beyond the margin",
        }
    }

    /// The verdict this reason gives.
    pub fn verdict(self) -> Verdict {
        match self {
            Reason::SameDirection | Reason::Equivalent => Verdict::Agrees,
            Reason::OppositeDirection
            | Reason::EffectBeyondMargin
            | Reason::PaperEffectRuledOut => Verdict::Disagrees,
            Reason::TooFewSeeds | Reason::EffectSizeUnclear | Reason::Inconclusive => {
                Verdict::Unresolved
            }
        }
    }
}

/// The reason (and so the verdict) for one comparison.
///
/// # Formula
/// ```text
/// paper "no change"  <=>  |paper| < margin          (otherwise the paper reports an effect)
///
/// no interval (n < 2)                                   -> TooFewSeeds         Unresolved
/// interval excludes 0 (lower > 0 or upper < 0):
///   effect, sign(paper) = sign of the interval          -> SameDirection       Agrees
///   effect, opposite sign                               -> OppositeDirection   Disagrees
///   no change, interval disjoint from [-margin, margin] -> EffectBeyondMargin  Disagrees
///   no change, otherwise                                -> EffectSizeUnclear   Unresolved
/// interval contains 0:
///   interval inside (-margin, margin), no change        -> Equivalent          Agrees
///   interval inside (-margin, margin), effect           -> PaperEffectRuledOut Disagrees
///   otherwise                                           -> Inconclusive        Unresolved
/// ```
/// In `PaperEffectRuledOut` the interval excludes the paper's value: it lies inside
/// `(-margin, margin)` and `|paper| >= margin`.
///
/// # Panics
/// If `margin` is not finite and positive, `paper` is not finite, or the interval has a NaN
/// end or `lower > upper`.
pub fn classify(interval: Option<Interval>, paper: f64, margin: f64) -> Reason {
    assert!(
        margin.is_finite() && margin > 0.0,
        "classify: expected a finite positive margin, found {margin}"
    );
    assert!(paper.is_finite(), "classify: expected a finite paper difference, found {paper}");
    let Some(interval) = interval else {
        return Reason::TooFewSeeds;
    };
    assert!(
        interval.lower <= interval.upper,
        "classify: expected an interval with lower <= upper, found [{}, {}]",
        interval.lower,
        interval.upper
    );
    let paper_effect = paper.abs() >= margin;
    if !interval.contains(0.0) {
        let ours_positive = interval.lower > 0.0;
        match (paper_effect, interval.beyond_margin(margin)) {
            (true, _) if (paper > 0.0) == ours_positive => Reason::SameDirection,
            (true, _) => Reason::OppositeDirection,
            (false, true) => Reason::EffectBeyondMargin,
            (false, false) => Reason::EffectSizeUnclear,
        }
    } else if interval.within_margin(margin) {
        if paper_effect { Reason::PaperEffectRuledOut } else { Reason::Equivalent }
    } else {
        Reason::Inconclusive
    }
}
