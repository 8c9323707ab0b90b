//! The results side: the committed records, the report and its sections, figures, ablation
//! pairs, the pre-registered comparisons and their verdicts, the time ledger, the warm-up
//! table. The helpers that train smoke runs are `crate::train`'s.

mod comparisons;
mod figures;
mod ledger;
mod preregistration;
mod report;
mod verdicts;
mod warmup_table;
