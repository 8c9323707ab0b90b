//! Networks (issue 5): encoders, decoder, pose net, motion net, counts and weight loading.

mod counts;
mod deformable;
mod determinism;
mod heads;
mod kernels;
mod pytorch_weights;
mod shapes;
mod weights;

use std::sync::{Mutex, MutexGuard};

/// Tests that seed burn's global RNG (or build big models) hold this lock.
static BACKEND_RNG: Mutex<()> = Mutex::new(());

/// Serialises tests that seed the backend RNG; a panicking test does not poison the others.
pub fn rng_lock() -> MutexGuard<'static, ()> {
    BACKEND_RNG.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
