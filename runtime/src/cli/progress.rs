//! Progress bars on standard error, drawn only when it is a terminal.

use std::io::{self, IsTerminal};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

pub(super) fn progress_bar(enabled: bool, duration: f64, what: &str) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new((duration * 1000.0).round().max(1.0) as u64);
    let style = ProgressStyle::with_template(
        "{spinner} {msg} [{elapsed_precise}] {wide_bar} {pos}/{len} ms simulated",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb.set_message(what.to_string());
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

/// The library's [`boxfish::Progress`] drawn as a bar on standard error,
/// only when it is a terminal (a log or a pipe gets nothing).
pub(super) struct TerminalProgress {
    bar: std::sync::Mutex<ProgressBar>,
    enabled: bool,
}

impl TerminalProgress {
    pub(super) fn new() -> Self {
        TerminalProgress {
            bar: std::sync::Mutex::new(ProgressBar::hidden()),
            enabled: io::stderr().is_terminal(),
        }
    }
}

impl boxfish::Progress for TerminalProgress {
    fn start(&self, what: &str, total: u64) {
        if !self.enabled {
            return;
        }
        let b = ProgressBar::with_draw_target(Some(total), indicatif::ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(&format!(
            "{what} {{bar:40}} {{pos}}/{{len}}, {{elapsed}} elapsed, ETA {{eta}} {{msg}}"
        )) {
            b.set_style(style);
        }
        if let Ok(mut bar) = self.bar.lock() {
            *bar = b;
        }
    }
    fn advance(&self, n: u64) {
        if let Ok(bar) = self.bar.lock() {
            bar.inc(n);
        }
    }
    fn note(&self, message: &str) {
        if let Ok(bar) = self.bar.lock() {
            bar.set_message(message.to_string());
        }
    }
    fn finish(&self) {
        if let Ok(bar) = self.bar.lock() {
            bar.finish_and_clear();
        }
    }
}
