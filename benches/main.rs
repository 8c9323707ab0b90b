//! The one criterion bench binary: one group per family.
fn main() {}
