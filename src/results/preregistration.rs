//! The pre-registered comparisons: the subset of the paper's ablations
//! that the budget allows to run with several seeds, fixed in a committed file
//! (`fixtures/preregistration.json`) before the runs, with the protocol's parameters, and
//! decided by [`crate::protocol::decide`] from the records of every seed.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::protocol::{Decision, PairedComparison, Params, decide};
use crate::record::RunGroup;
use crate::results::comparisons::{COMPARISONS, Comparison};
use crate::results::rows::{RowResult, collect};
use crate::train::config::TrainProfile;

/// The committed pre-registration, embedded so that the binary decides what was registered.
pub const PREREGISTRATION: &str = include_str!("../../fixtures/preregistration.json");

/// One registered comparison: two rows of [`COMPARISONS`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegisteredPair {
    /// The row without the change.
    pub base: String,
    /// The row with it.
    pub with: String,
}

/// `fixtures/preregistration.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preregistration {
    /// When it was registered (ISO date), before any of its seeds beyond the first ran.
    pub registered: String,
    /// Why this subset, in words (the budget, the noise floor it was planned from).
    pub rationale: String,
    /// The profile the runs use.
    pub profile: TrainProfile,
    /// Their optimiser steps (`null`: the profile's); the campaign's 500 are
    /// DIFFERENCE(mini-campaign-budget).
    pub steps: Option<u64>,
    /// The run seeds, each a group `results/<profile>[-<N>steps][-seed<S>]`.
    pub seeds: Vec<u64>,
    /// The metric compared (only `abs_rel`).
    pub metric: String,
    /// The equivalence margin in abs_rel: a paper difference below it counts as no change.
    pub margin: f64,
    /// The family-wise alpha of Holm's procedure.
    pub alpha: f64,
    /// The comparisons, decided as one family.
    pub comparisons: Vec<RegisteredPair>,
}

impl Preregistration {
    /// Parses and checks `text` read from `path`: known metric, at least two seeds, no seed
    /// twice, every pair one of the paper's ablations and none twice, valid parameters.
    ///
    /// # Errors
    /// [`Error::Parse`] or [`Error::Invalid`] naming `path` and what was expected.
    pub fn parse(path: &Path, text: &str) -> Result<Preregistration> {
        let p: Preregistration = serde_json::from_str(text)
            .map_err(|e| Error::parse(path, format!("expected a pre-registration: {e}")))?;
        let bad = |what: String| Err(Error::invalid(path.display().to_string(), what));
        if p.metric != "abs_rel" {
            return bad(format!("expected the metric \"abs_rel\", found {:?}", p.metric));
        }
        let mut seeds = p.seeds.clone();
        seeds.sort_unstable();
        seeds.dedup();
        if seeds.len() != p.seeds.len() || seeds.len() < 2 {
            return bad(format!("expected at least two distinct seeds, found {:?}", p.seeds));
        }
        for (i, pair) in p.comparisons.iter().enumerate() {
            if p.comparisons[..i].contains(pair) {
                return bad(format!(
                    "comparison {} -> {} is registered twice",
                    pair.base, pair.with
                ));
            }
            if pair_of(pair).is_none() {
                return bad(format!(
                    "expected one of the paper's ablations (results::comparisons), found {} -> {}",
                    pair.base, pair.with
                ));
            }
        }
        if p.comparisons.is_empty() {
            return bad("expected at least one comparison, found none".to_string());
        }
        p.params()
            .validate()
            .map_err(|e| Error::invalid(path.display().to_string(), e.to_string()))?;
        Ok(p)
    }

    /// The committed pre-registration.
    ///
    /// # Panics
    /// Never for the committed file (a test parses it).
    pub fn committed() -> Preregistration {
        Preregistration::parse(Path::new("fixtures/preregistration.json"), PREREGISTRATION)
            .expect("the committed pre-registration parses")
    }

    /// The protocol's parameters.
    pub fn params(&self) -> Params {
        Params { alpha: self.alpha, ..Params::with_margin(self.margin) }
    }

    /// The group of `seed`'s runs.
    pub fn group(&self, seed: u64) -> String {
        self.run_group(seed).to_string()
    }

    /// The group of `seed`'s runs, as a type.
    pub fn run_group(&self, seed: u64) -> RunGroup {
        RunGroup::of(self.profile, self.steps, seed)
    }
}

fn pair_of(pair: &RegisteredPair) -> Option<&'static Comparison> {
    COMPARISONS.iter().find(|c| c.base == pair.base && c.with == pair.with)
}

/// One registered comparison's paired differences over the seeds whose records hold both
/// rows computed on the same kind of CPU (seeds in registered order), and the seeds whose two
/// rows were computed on different kinds ([`crate::train::run::RunChecksums::cpu`]): left
/// out, because burn's flex kernels change the bits with the CPU's features (REPRODUCING.md,
/// "Results"), so such a difference mixes the switched method with the machine.
pub fn paired_comparison(
    pair: &RegisteredPair,
    per_seed: &[(u64, Vec<RowResult>)],
) -> (PairedComparison, Vec<u64>) {
    let comparison = pair_of(pair).expect("a registered pair is an ablation");
    let finished = |results: &[RowResult], id: &str| {
        results
            .iter()
            .find(|r| r.row.id == id)
            .and_then(|r| r.run.as_ref())
            .map(|(m, c, _)| (m.metrics.abs_rel as f64, c.cpu.clone()))
    };
    let paper = |results: &[RowResult], id: &str| {
        results.iter().find(|r| r.row.id == id).map(|r| r.row.paper.abs_rel)
    };
    let first = &per_seed.first().expect("at least one seed").1;
    let paper_difference = match (paper(first, &pair.with), paper(first, &pair.base)) {
        (Some(w), Some(b)) => w - b,
        _ => f64::NAN,
    };
    let mut differences = Vec::new();
    let mut mixed_cpu = Vec::new();
    for (seed, results) in per_seed {
        if let (Some((with, with_cpu)), Some((base, base_cpu))) =
            (finished(results, &pair.with), finished(results, &pair.base))
        {
            if with_cpu == base_cpu {
                differences.push(with - base);
            } else {
                mixed_cpu.push(*seed);
            }
        }
    }
    let paired = PairedComparison::new(
        format!("{}: {} -> {}", comparison.change.name(), pair.base, pair.with),
        paper_difference,
        differences,
    );
    (paired, mixed_cpu)
}

/// A registered comparison and, once some seed has both rows, its decision.
#[derive(Debug, Clone, PartialEq)]
pub struct RegisteredOutcome {
    /// The paper's difference and ours per seed.
    pub comparison: PairedComparison,
    /// `None` while no seed has both rows recorded.
    pub decision: Option<Decision>,
    /// The seeds whose two rows are recorded from different kinds of CPU, left out of the
    /// differences ([`paired_comparison`]).
    pub mixed_cpu: Vec<u64>,
}

/// The decisions of the registered family from the records in `results_dir`. The family
/// decided together (Holm) is the comparisons with at least two seeds; one with no seed yet
/// has no decision.
///
/// # Errors
/// An unreadable record, or invalid values ([`decide`]).
pub fn decide_registered(
    registration: &Preregistration,
    results_dir: &Path,
) -> Result<Vec<RegisteredOutcome>> {
    let per_seed: Vec<(u64, Vec<RowResult>)> = registration
        .seeds
        .iter()
        .map(|&seed| Ok((seed, collect(results_dir, &registration.group(seed))?)))
        .collect::<Result<_>>()?;
    let (comparisons, mixed): (Vec<PairedComparison>, Vec<Vec<u64>>) =
        registration.comparisons.iter().map(|pair| paired_comparison(pair, &per_seed)).unzip();
    let run: Vec<PairedComparison> =
        comparisons.iter().filter(|c| !c.differences.is_empty()).cloned().collect();
    let mut decisions = decide(&run, &registration.params())?.into_iter();
    Ok(comparisons
        .into_iter()
        .zip(mixed)
        .map(|(comparison, mixed_cpu)| {
            let decision = if comparison.differences.is_empty() { None } else { decisions.next() };
            RegisteredOutcome { comparison, decision, mixed_cpu }
        })
        .collect())
}

/// The markdown table of the registered comparisons' verdicts.
pub fn render(registration: &Preregistration, outcomes: &[RegisteredOutcome]) -> String {
    let mut out = format!(
        "Pre-registered comparisons (`fixtures/preregistration.json`, registered {}; seeds {:?}; \
         abs_rel, paired by seed; Holm at family-wise alpha {} over the comparisons with at least \
         two seeds; equivalence margin {}; MDE at power 0.8):\n\n\
         | comparison | paper | seeds | ours (mean) | interval | MDE | verdict | why |\n|---|---|---|---|---|---|---|---|\n",
        registration.registered, registration.seeds, registration.alpha, registration.margin
    );
    for o in outcomes {
        let c = &o.comparison;
        match &o.decision {
            None => out.push_str(&format!(
                "| {} | {:+.3} | 0 | | | | {} | |\n",
                c.name,
                c.paper,
                not_decided(o)
            )),
            Some(d) => {
                let (interval, mde) = match &d.test {
                    Some(t) => (
                        format!("[{:+.4}, {:+.4}]", t.interval.lower, t.interval.upper),
                        format!("{:.4}", t.mde),
                    ),
                    None => (String::new(), String::new()),
                };
                out.push_str(&format!(
                    "| {} | {:+.3} | {} | {:+.4} | {interval} | {mde} | {} | {} |\n",
                    c.name,
                    c.paper,
                    d.summary.n,
                    d.summary.mean,
                    d.verdict().word(),
                    d.reason.words()
                ));
            }
        }
    }
    out.push_str(&mixed_cpu_note(outcomes));
    out
}

/// The verdict cell of an outcome without a decision: `not run`, or `not paired` when some
/// seed ran both rows on different kinds of CPU.
pub fn not_decided(outcome: &RegisteredOutcome) -> &'static str {
    if outcome.mixed_cpu.is_empty() { "not run" } else { "not paired" }
}

/// The lines under a table of `outcomes` that name the seeds left out of a comparison because
/// its two rows were computed on different kinds of CPU; empty when none was.
pub fn mixed_cpu_note(outcomes: &[RegisteredOutcome]) -> String {
    let mut out = String::new();
    for o in outcomes.iter().filter(|o| !o.mixed_cpu.is_empty()) {
        out.push_str(&format!(
            "\nLeft out of `{}`: seeds {:?}, whose two rows were computed on different kinds of \
             CPU (the records' `cpu`); rerun both rows of such a seed on one kind.\n",
            o.comparison.name, o.mixed_cpu
        ));
    }
    out
}

/// The forest plot's rows ([`crate::plots::forest`]) of the registered outcomes.
pub fn forest_rows(outcomes: &[RegisteredOutcome]) -> Vec<crate::plots::forest::ForestRow> {
    outcomes
        .iter()
        .map(|o| crate::plots::forest::ForestRow {
            label: o.comparison.name.clone(),
            paper: o.comparison.paper,
            seeds: o.comparison.differences.len(),
            mean: o.decision.as_ref().map(|d| d.summary.mean),
            interval: o
                .decision
                .as_ref()
                .and_then(|d| d.test.as_ref())
                .map(|t| (t.interval.lower, t.interval.upper)),
            verdict: match &o.decision {
                Some(d) => d.verdict().word().to_string(),
                None => "not run".to_string(),
            },
        })
        .collect()
}
