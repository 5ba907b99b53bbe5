//! Warnings: things a spec may say that load and simulate, but that a reader
//! should look at. They point into the spec file like errors do.

use std::fmt;
use std::ops::Range;

use miette::{NamedSource, Severity};

use crate::error::{Report, line_column};

/// Relative slack of the triangle inequality, so that a body that sits
/// exactly on its boundary (a thin plate: `I_z = I_x + I_y`) does not warn
/// because of rounding in the unit conversion.
pub const TRIANGLE_TOLERANCE: f64 = 1e-9;

/// Something in a spec that is allowed but probably not meant.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecWarning {
    /// Path of the spec file as given to the loader.
    pub path: String,
    /// 1-based line and column of the text the warning is about.
    pub line: usize,
    pub column: usize,
    /// Dotted path of the field, e.g. `body[1].inertia`.
    pub field: String,
    /// What is odd, in one sentence.
    pub message: String,
    /// Why it matters, or how to change it.
    pub help: Option<String>,
    span: Range<usize>,
    source_text: String,
}

impl SpecWarning {
    pub fn new(
        path: &str,
        source_text: &str,
        span: Range<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        let start = span.start.min(source_text.len());
        let end = span.end.clamp(start, source_text.len());
        let (line, column) = line_column(source_text, start);
        SpecWarning {
            path: path.to_string(),
            line,
            column,
            field: field.into(),
            message: message.into(),
            help: None,
            span: start..end,
            source_text: source_text.to_string(),
        }
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// The text the warning is about.
    pub fn snippet(&self) -> &str {
        &self.source_text[self.span.clone()]
    }

    /// The byte range of that text in the spec.
    pub fn span(&self) -> Range<usize> {
        self.span.clone()
    }

    /// A multi-line report in the style of [`crate::SpecError::render`]:
    /// file:line:col, the source line with a marker under the text, and the
    /// help, marked as a warning rather than an error.
    pub fn render(&self) -> String {
        let report = Report {
            severity: Severity::Warning,
            path: &self.path,
            line: self.line,
            column: self.column,
            field: &self.field,
            message: &self.message,
            help: self.help.as_deref(),
            span: self.span.clone(),
            src: NamedSource::new(self.path.clone(), self.source_text.clone()),
        };
        report.render().unwrap_or_else(|| self.to_string())
    }
}

impl fmt::Display for SpecWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: warning: in `{}`: {}",
            self.path, self.line, self.column, self.field, self.message
        )?;
        if let Some(help) = &self.help {
            write!(f, "; {help}")?;
        }
        Ok(())
    }
}

/// The axis (0, 1, 2) whose principal moment of inertia exceeds the sum of
/// the other two, if any: such a tensor may be positive definite, yet no
/// distribution of non-negative mass has it. At most one axis can fail.
///
/// Moments of a rigid body about its principal axes through any point satisfy
/// `I_a <= I_b + I_c` for every permutation, since `I_b + I_c - I_a` is twice
/// the body's second moment of mass along axis `a`. Equality is a body with
/// no extent along `a` (a thin plate); [`TRIANGLE_TOLERANCE`] lets it pass.
/// See docs/model.md 11.
pub fn triangle_violation(principal: [f64; 3]) -> Option<usize> {
    (0..3).find(|&a| {
        let others = principal[(a + 1) % 3] + principal[(a + 2) % 3];
        principal[a] > others * (1.0 + TRIANGLE_TOLERANCE)
    })
}

/// A number with at most four significant digits, without trailing zeros:
/// `8.33e-5`, `1.43e-5`.
pub(crate) fn short(x: f64) -> String {
    let s = format!("{x:.3e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_inequality() {
        // Table I's pectoral fin: I_y > I_x + I_z.
        assert_eq!(triangle_violation([0.3e-5, 8.33e-5, 1.13e-5]), Some(1));
        // Table I's tail and body.
        assert_eq!(triangle_violation([0.333e-5, 8.01e-5, 7.68e-5]), None);
        assert_eq!(triangle_violation([1045e-5, 1049e-5, 321e-5]), None);
        // A thin plate sits on the boundary, whatever the rounding.
        assert_eq!(
            triangle_violation([0.3e-5, 8.33e-5, 0.3e-5 + 8.33e-5]),
            None
        );
        assert_eq!(triangle_violation([0.3e-5, 8.33e-5, 8.63e-5]), None);
        // Just beyond it.
        assert_eq!(triangle_violation([1.0, 1.0, 2.0 + 1e-6]), Some(2));
        assert_eq!(triangle_violation([3.0, 1.0, 1.0]), Some(0));
        // Overflow of the sum cannot make a finite value fail.
        assert_eq!(triangle_violation([f64::MAX, f64::MAX, f64::MAX]), None);
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(8.33e-5), "8.33e-5");
        assert_eq!(short(0.3e-5 + 1.13e-5), "1.43e-5");
        assert_eq!(short(1e-2), "1e-2");
        assert_eq!(short(1.04567e-2), "1.046e-2");
    }
}
