//! Number parsing and formatting shared by the text formats.

/// Parses a number as Rust, C and Fortran write it, including Fortran's
/// exponent without `E` (`1.234-105`), `NaN` and `Infinity`.
pub(crate) fn parse_number(s: &str) -> Option<f64> {
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    // Fortran drops the E when a three-digit exponent does not fit: "1.5-100".
    let b = s.as_bytes();
    let pos = (1..b.len())
        .rev()
        .find(|&i| (b[i] == b'-' || b[i] == b'+') && b[i - 1].is_ascii_digit())?;
    let (m, e) = s.split_at(pos);
    format!("{m}E{e}").parse::<f64>().ok()
}

/// Formats a value so that it reads back exactly (shortest round-trip form):
/// plain decimal for moderate magnitudes, scientific otherwise.
pub(crate) fn format_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
