//! Experiment rows as data: one file per paper table under `fixtures/experiments/`, one
//! entry per row with its paper id, its settings in the paper's vocabulary and the paper's
//! seven metrics. [`load_table`] reads and validates a file; [`crate::train::config`] turns a row into a
//! complete training configuration. The row types and their reader are in `row` (private;
//! its types are re-exported here).

mod row;

pub use row::{
    DepthEncoder, ExperimentRow, Occlusion, PaperMetrics, Representation, Table, TableRow,
    load_table, parse_table,
};
