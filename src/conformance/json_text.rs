//! Low-level JSON text helpers for the golden files: number formatting that reads back
//! exactly, string escaping, and tolerant reading of the non-standard tokens `NaN`,
//! `Infinity` and `-Infinity` that other implementations' JSON writers emit (Python's `json`
//! does), so that they are reported by case and field instead of as a syntax error.

/// The non-finite tokens recognised by [`quote_non_finite`].
pub const NON_FINITE: [&str; 3] = ["NaN", "Infinity", "-Infinity"];

/// A float32 in the shortest decimal form that reads back, through f64 as JSON readers do,
/// to the same float32.
///
/// # Panics
/// If `value` is not finite (goldens never hold NaN or infinity).
pub fn number_f32(value: f32) -> String {
    assert!(value.is_finite(), "number_f32: {value} is not finite");
    let text = shortest(value.to_string(), format!("{value:e}"), value.abs() as f64);
    let reads_back = text.parse::<f64>().map(|v| (v as f32).to_bits() == value.to_bits());
    if reads_back == Ok(true) {
        text
    } else {
        // Double rounding (decimal -> f64 -> f32) can miss for a decimal right at a rounding
        // boundary; the f64 form of the value itself always reads back exactly.
        number_f64(value as f64)
    }
}

/// An f64 in its shortest round-trip form.
///
/// # Panics
/// If `value` is not finite.
pub fn number_f64(value: f64) -> String {
    assert!(value.is_finite(), "number_f64: {value} is not finite");
    shortest(value.to_string(), format!("{value:e}"), value.abs())
}

/// Plain notation for moderate magnitudes, exponent notation otherwise; both carry the same
/// shortest digits.
fn shortest(plain: String, exponent: String, magnitude: f64) -> String {
    if magnitude == 0.0 || (1e-4..1e9).contains(&magnitude) { plain } else { exponent }
}

/// A JSON string literal.
pub fn string(text: &str) -> String {
    serde_json::to_string(text).expect("a string always serialises")
}

/// Rewrites the bare tokens `NaN`, `Infinity` and `-Infinity` outside string literals as the
/// strings `"NaN"`, `"Infinity"` and `"-Infinity"`, leaving everything else untouched.
pub fn quote_non_finite(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("NaN") && !text.contains("Infinity") {
        return std::borrow::Cow::Borrowed(text);
    }
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len() + 16);
    let (mut index, mut in_string, mut escaped) = (0, false, false);
    while index < bytes.len() {
        let byte = bytes[index];
        if in_string {
            match (escaped, byte) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_string = false,
                _ => {}
            }
        } else if byte == b'"' {
            in_string = true;
        } else if let Some(token) = NON_FINITE.iter().find(|t| text[index..].starts_with(**t)) {
            out.push('"');
            out.push_str(token);
            out.push('"');
            index += token.len();
            continue;
        }
        let next = text[index..].chars().next().map_or(1, char::len_utf8);
        out.push_str(&text[index..index + next]);
        index += next;
    }
    std::borrow::Cow::Owned(out)
}
