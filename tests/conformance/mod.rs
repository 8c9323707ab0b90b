//! The conformance suite: goldens pass on every backend, writing is reproducible, `verify`
//! works end to end, bad input gives clear errors, and the contract documents every id.

mod bad_input;
mod cli;
mod contract_doc;
mod goldens;
mod loss;
mod row_loss;
