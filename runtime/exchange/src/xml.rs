//! The little XML the writers need: escaped text and numbers.

/// Text safe in an XML attribute or comment.
pub(crate) fn escaped(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace("--", "- -")
}

/// Numbers as an attribute's value: shortest round-trip decimals, so that a
/// reader gets the same doubles back.
pub(crate) fn numbers(xs: &[f64]) -> String {
    xs.iter()
        .map(|x| format!("{:?}", if *x == 0.0 { 0.0 } else { *x }))
        .collect::<Vec<_>>()
        .join(" ")
}
