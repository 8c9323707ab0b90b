//! The conformance suite: goldens pass on every backend, writing is reproducible, `verify`
//! works end to end, and bad input gives clear errors.

mod bad_input;
mod cli;
mod goldens;
mod loss;
mod row_loss;
