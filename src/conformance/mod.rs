//! The golden-file contract (conformance suite v1).
