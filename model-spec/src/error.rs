//! Errors that point into the spec file: file, line, column, field, the
//! offending text, and what was expected.

use std::fmt;
use std::ops::Range;

use miette::{
    Diagnostic, GraphicalReportHandler, GraphicalTheme, NamedSource, Severity, SourceSpan,
};

/// One mistake in a spec file.
#[derive(Debug, Clone)]
pub struct SpecError {
    /// Path of the spec file as given to the loader.
    pub path: String,
    /// 1-based line and column of the offending text.
    pub line: usize,
    pub column: usize,
    /// Dotted path of the field, e.g. `frame[2].parent` or `force_law[0].definitions[3]`.
    pub field: String,
    /// What is wrong and what was expected.
    pub message: String,
    /// An optional hint (nearest valid name and the like).
    pub help: Option<String>,
    span: Range<usize>,
    source_text: String,
}

impl SpecError {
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
        SpecError {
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
        let report = Report {
            severity: Severity::Error,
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

/// 1-based line and column (in characters) of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..offset].chars().count() + 1;
    (line, column)
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: in `{}`: {}",
            self.path, self.line, self.column, self.field, self.message
        )?;
        if !self.snippet().is_empty() {
            write!(f, " (found `{}`)", self.snippet())?;
        }
        if let Some(help) = &self.help {
            write!(f, "; {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecError {}

/// miette's view of a located message (a [`SpecError`] or a
/// [`crate::SpecWarning`]), used only for rendering, so that both read alike.
pub(crate) struct Report<'a> {
    pub severity: Severity,
    pub path: &'a str,
    pub line: usize,
    pub column: usize,
    pub field: &'a str,
    pub message: &'a str,
    pub help: Option<&'a str>,
    pub span: Range<usize>,
    pub src: NamedSource<String>,
}

impl Report<'_> {
    /// The graphical report without colours, or `None` if miette fails.
    pub fn render(&self) -> Option<String> {
        let mut out = String::new();
        let handler = GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor());
        handler.render_report(&mut out, self).ok()?;
        Some(out)
    }
}

impl fmt::Debug for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Report")
            .field("severity", &self.severity)
            .field("path", &self.path)
            .field("line", &self.line)
            .field("column", &self.column)
            .field("field", &self.field)
            .field("message", &self.message)
            .finish()
    }
}

impl fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: in `{}`: {}",
            self.path, self.line, self.column, self.field, self.message
        )
    }
}

impl std::error::Error for Report<'_> {}

impl Diagnostic for Report<'_> {
    fn severity(&self) -> Option<Severity> {
        Some(self.severity)
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help.map(|h| Box::new(h) as Box<dyn fmt::Display + 'a>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.src)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let span = SourceSpan::from(self.span.start..self.span.end.max(self.span.start));
        Some(Box::new(std::iter::once(
            miette::LabeledSpan::new_with_span(Some(self.field.to_string()), span),
        )))
    }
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
