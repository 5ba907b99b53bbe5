//! A stage of a long job, reported to the caller's [`Progress`].

use boxfish_studies::Progress;

/// A stage of a long job on the caller's [`Progress`].
pub struct Stage<'a>(&'a dyn Progress);

pub fn progress_bar<'a>(progress: &'a dyn Progress, len: u64, what: &str) -> Stage<'a> {
    progress.start(what, len);
    Stage(progress)
}

impl Stage<'_> {
    pub fn inc(&self, n: u64) {
        self.0.advance(n);
    }
    pub fn finish_and_clear(&self) {
        self.0.finish();
    }
}
