//! The real `boxfish` binary, run in a folder.

use std::path::Path;
use std::process::{Command, Output};

/// `boxfish ARGS...` in `dir`.
pub fn boxfish(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_boxfish"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the boxfish binary runs")
}

/// `boxfish ARGS...` in `dir`, which must exit 0.
pub fn succeeds(args: &[&str], dir: &Path) -> Output {
    let o = boxfish(args, dir);
    assert_eq!(o.status.code(), Some(0), "boxfish {args:?}: {}", stderr(&o));
    o
}

/// What it wrote to standard error.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
