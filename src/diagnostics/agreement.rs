//! How well a predicted mask matches a true one.

use serde::{Deserialize, Serialize};

/// The confusion counts of a predicted mask against a true one, and the three scores that
/// follow from them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MaskAgreement {
    /// Predicted and true.
    pub true_positive: u64,
    /// Predicted, not true.
    pub false_positive: u64,
    /// True, not predicted.
    pub false_negative: u64,
    /// Neither.
    pub true_negative: u64,
}

impl MaskAgreement {
    /// `TP / (TP + FP)`: the share of predicted pixels that are true; `None` when nothing
    /// is predicted.
    pub fn precision(&self) -> Option<f64> {
        ratio(self.true_positive, self.true_positive + self.false_positive)
    }

    /// `TP / (TP + FN)`: the share of true pixels that are predicted; `None` when nothing is
    /// true.
    pub fn recall(&self) -> Option<f64> {
        ratio(self.true_positive, self.true_positive + self.false_negative)
    }

    /// `TP / (TP + FP + FN)`: intersection over union; `None` when both masks are empty.
    pub fn iou(&self) -> Option<f64> {
        ratio(self.true_positive, self.true_positive + self.false_positive + self.false_negative)
    }

    /// The counts of two masks (or images) together.
    pub fn combine(self, other: MaskAgreement) -> MaskAgreement {
        MaskAgreement {
            true_positive: self.true_positive + other.true_positive,
            false_positive: self.false_positive + other.false_positive,
            false_negative: self.false_negative + other.false_negative,
            true_negative: self.true_negative + other.true_negative,
        }
    }
}

fn ratio(numerator: u64, denominator: u64) -> Option<f64> {
    (denominator > 0).then(|| numerator as f64 / denominator as f64)
}

/// The confusion counts of `predicted` against `truth`, pixel by pixel.
///
/// # Formula
/// ```text
/// TP = #(p and t)   FP = #(p and not t)   FN = #(not p and t)   TN = #(not p and not t)
/// ```
///
/// # Panics
/// If the two masks differ in length.
pub fn mask_agreement(predicted: &[bool], truth: &[bool]) -> MaskAgreement {
    assert_eq!(
        predicted.len(),
        truth.len(),
        "mask_agreement: the predicted mask has {} pixels, the true one {}",
        predicted.len(),
        truth.len()
    );
    let mut counts =
        MaskAgreement { true_positive: 0, false_positive: 0, false_negative: 0, true_negative: 0 };
    for (&p, &t) in predicted.iter().zip(truth) {
        match (p, t) {
            (true, true) => counts.true_positive += 1,
            (true, false) => counts.false_positive += 1,
            (false, true) => counts.false_negative += 1,
            (false, false) => counts.true_negative += 1,
        }
    }
    counts
}
