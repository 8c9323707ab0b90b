//! The one criterion bench binary: one group per family. Benches are not tests: nothing
//! here asserts a time.

mod depth_repr;
mod metrics;
mod photometric;

criterion::criterion_main!(depth_repr::benches, metrics::benches, photometric::benches);
