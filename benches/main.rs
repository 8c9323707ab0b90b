//! The one criterion bench binary: one group per family. Benches are not tests: nothing
//! here asserts a time.

mod conv;
mod data;
mod depth_repr;
mod geometry;
mod masks;
mod metrics;
mod nn;
mod photometric;
mod train;

criterion::criterion_group!(conv_benches, conv::benches);
criterion::criterion_group!(nn_benches, nn::benches);
criterion::criterion_group!(train_benches, train::benches);

criterion::criterion_main!(
    conv_benches,
    data::benches,
    depth_repr::benches,
    geometry::benches,
    masks::benches,
    metrics::benches,
    nn_benches,
    photometric::benches,
    train_benches
);
