//! The CPU feature fingerprint recorded next to pinned checksums.
//!
//! burn's flex backend picks SIMD and matmul kernels from the CPU's features at run time, so
//! the bits of a trained model hold for one feature set. A checksum pinned on one machine is
//! compared only on a machine with the same fingerprint; on another, the comparison is
//! reported as "not comparable" instead of failing mysteriously.

/// `<arch>: <detected features>`, features in a fixed order.
pub fn cpu_fingerprint() -> String {
    let features = detected_features();
    format!("{}: {}", std::env::consts::ARCH, features.join(" "))
}

#[cfg(target_arch = "x86_64")]
fn detected_features() -> Vec<&'static str> {
    let mut out = Vec::new();
    macro_rules! probe {
        ($($name:tt),*) => {
            $( if std::arch::is_x86_feature_detected!($name) { out.push($name); } )*
        };
    }
    probe!(
        "sse4.1",
        "sse4.2",
        "avx",
        "avx2",
        "fma",
        "f16c",
        "avx512f",
        "avx512bw",
        "avx512dq",
        "avx512vl",
        "avx512vnni",
        "avx512bf16",
        "avx512fp16"
    );
    out
}

#[cfg(target_arch = "aarch64")]
fn detected_features() -> Vec<&'static str> {
    let mut out = Vec::new();
    macro_rules! probe {
        ($($name:tt),*) => {
            $( if std::arch::is_aarch64_feature_detected!($name) { out.push($name); } )*
        };
    }
    probe!("neon", "fp16", "dotprod", "sve", "sve2", "i8mm", "bf16");
    out
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
fn detected_features() -> Vec<&'static str> {
    Vec::new()
}
