//! One located message for everything the loader reports: an error that
//! stops the load or a warning that lets it go on. Both point into the spec
//! file (file, line, column, field, the offending text) and render alike.

use std::fmt;
use std::ops::Range;

use miette::{GraphicalReportHandler, GraphicalTheme, NamedSource, SourceSpan};

/// Whether a [`Diagnostic`] stops the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The spec is refused.
    Error,
    /// The spec loads, but a reader should look (see [`crate::Spec::warnings`]).
    Warning,
}

/// A message that points into a spec file.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// Path of the spec file as given to the loader.
    pub path: String,
    /// 1-based line and column of the offending text.
    pub line: usize,
    pub column: usize,
    /// Dotted path of the field, e.g. `frame[2].parent` or `force_law[0].definitions[3]`.
    pub field: String,
    /// What is wrong (or odd) and what was expected.
    pub message: String,
    /// An optional hint (nearest valid name, why it matters, and the like).
    pub help: Option<String>,
    span: Range<usize>,
    source_text: String,
}

/// A mistake in a spec file: a [`Diagnostic`] of [`Severity::Error`].
pub type SpecError = Diagnostic;

/// Something in a spec that is allowed but probably not meant: a
/// [`Diagnostic`] of [`Severity::Warning`].
pub type SpecWarning = Diagnostic;

impl Diagnostic {
    /// An error at `span` of `source_text`.
    pub fn error(
        path: &str,
        source_text: &str,
        span: Range<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::at(Severity::Error, path, source_text, span, field, message)
    }

    /// A warning at `span` of `source_text`.
    pub fn warning(
        path: &str,
        source_text: &str,
        span: Range<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::at(Severity::Warning, path, source_text, span, field, message)
    }

    fn at(
        severity: Severity,
        path: &str,
        source_text: &str,
        span: Range<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        let start = span.start.min(source_text.len());
        let end = span.end.clamp(start, source_text.len());
        let (line, column) = line_column(source_text, start);
        Diagnostic {
            severity,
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

    /// The offending text itself.
    pub fn snippet(&self) -> &str {
        &self.source_text[self.span.clone()]
    }

    /// The byte range of the offending text.
    pub fn span(&self) -> Range<usize> {
        self.span.clone()
    }

    /// A multi-line report with the source line and a marker under the
    /// offending text (no colours, so it reads the same in a build log).
    pub fn render(&self) -> String {
        let mut out = String::new();
        let handler = GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor());
        let report = Report {
            diagnostic: self,
            src: NamedSource::new(self.path.clone(), self.source_text.clone()),
        };
        match handler.render_report(&mut out, &report) {
            Ok(()) => out,
            Err(_) => self.to_string(),
        }
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..offset].chars().count() + 1;
    (line, column)
}

/// The closest of `candidates` to `name`, if it is close enough to be a typo.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro_winkler(name, c), c))
        .filter(|(score, _)| *score > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

/// One line: an error names the offending text, a warning says it is one.
impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (path, line, column) = (&self.path, self.line, self.column);
        match self.severity {
            Severity::Error => write!(
                f,
                "{path}:{line}:{column}: in `{}`: {}",
                self.field, self.message
            )?,
            Severity::Warning => write!(
                f,
                "{path}:{line}:{column}: warning: in `{}`: {}",
                self.field, self.message
            )?,
        }
        if self.severity == Severity::Error && !self.snippet().is_empty() {
            write!(f, " (found `{}`)", self.snippet())?;
        }
        if let Some(help) = &self.help {
            write!(f, "; {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}

/// miette's view of a [`Diagnostic`] with its named source, used only for
/// rendering.
struct Report<'a> {
    diagnostic: &'a Diagnostic,
    src: NamedSource<String>,
}

impl fmt::Debug for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.diagnostic, f)
    }
}

impl fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = self.diagnostic;
        write!(
            f,
            "{}:{}:{}: in `{}`: {}",
            d.path, d.line, d.column, d.field, d.message
        )
    }
}

impl std::error::Error for Report<'_> {}

impl miette::Diagnostic for Report<'_> {
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.diagnostic.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        let help = self.diagnostic.help.as_ref();
        help.map(|h| Box::new(h) as Box<dyn fmt::Display + 'a>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.src)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let span = &self.diagnostic.span;
        let span = SourceSpan::from(span.start..span.end.max(span.start));
        Some(Box::new(std::iter::once(
            miette::LabeledSpan::new_with_span(Some(self.diagnostic.field.to_string()), span),
        )))
    }
}
