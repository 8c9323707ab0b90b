//! The one criterion bench binary: one group per family.

mod data;

criterion::criterion_main!(data::benches);
