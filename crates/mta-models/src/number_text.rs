//! Numbers as the error messages write them.

/// `x` as written by a person: `1e308` rather than its 309 digits, `1e-12` rather than
/// `0.000000000001`; ordinary values as `Display` prints them.
pub(crate) fn short(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-6..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}
