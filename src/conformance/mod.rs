//! The golden-file contract, conformance suite v1 (`docs/conformance-v1.md`, restated in
//! `docs/contract.md`).
//!
//! - [`format`]: the file format, its reader (errors name file, case and field) and its
//!   reproducible writer;
//! - [`registry`]: every function id with inputs, parameters, defaults, tolerance, our
//!   implementation and the golden cases; [`families`] holds the cases and adapters;
//! - [`compare`]: the tolerance rule, `|actual - expected| <= abs + rel * |expected|`;
//! - [`check`]: our implementation against golden files (`goldens check`, `cargo test`);
//! - [`write`]: `goldens write`;
//! - [`verify`]: another implementation's output files against the goldens;
//! - [`table`]: the per-function report; [`backends`]: one column per backend;
//! - [`args`]: validated access to a case's parameters and inputs; [`json_text`]: number
//!   formatting that reads back exactly, escaping, and `NaN`/`Infinity` tokens.

pub mod args;
pub mod backends;
pub mod check;
pub mod compare;
pub mod families;
pub mod format;
pub mod json_text;
pub mod registry;
pub mod table;
pub mod verify;
pub mod write;
