//! Pure tensor functions, one family per file.
