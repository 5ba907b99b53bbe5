//! A CSV file that rows are appended to and that a rerun resumes (the
//! sweep's output, the optimiser's `evaluations.csv`): created with its
//! header, or its header checked, a torn last line dropped and the rows it
//! already holds read back.

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::sweep::csv::{measure_columns, one_line, split_csv_line};
use crate::sweep::grid::Point;

/// Why [`open_appending`] would not touch a file; each caller words it.
pub(crate) enum Refusal {
    /// The file could not be opened, read or written: the whole message.
    Io(String),
    /// No whole line, and what is there is not the start of the header:
    /// the file's start, on one line.
    Foreign(String),
    /// The whole lines are not UTF-8.
    NotText,
    /// The first line is another header (without its newline).
    OtherHeader(String),
    /// A row the caller refused: the whole message.
    Row(String),
}

/// Open `path` for appending rows under `header` (with its newline).
///
/// An empty file, or one holding only a torn start of `header`, is started
/// afresh with the header. Otherwise its first line must be `header`, and
/// every whole line after it is given to `row` (its 1-based line number and
/// its text without the newline), which may refuse it; then a torn last
/// line (what a killed writer leaves) is dropped and the file is positioned
/// at its end.
pub(crate) fn open_appending(
    path: &Path,
    header: &str,
    mut row: impl FnMut(usize, &str) -> Result<(), String>,
) -> Result<File, Refusal> {
    let shown = path.display();
    let io = |what: &str, e: std::io::Error| Refusal::Io(format!("cannot {what} {shown}: {e}"));
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| io("open", e))?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).map_err(|e| io("read", e))?;
    // Everything up to the last newline is whole; what follows is a torn row.
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if whole == 0 {
        // Empty, or only a torn header: start afresh if it is ours.
        if !header.as_bytes().starts_with(&bytes) {
            return Err(Refusal::Foreign(one_line(&String::from_utf8_lossy(&bytes))));
        }
        file.set_len(0).map_err(|e| io("truncate", e))?;
        file.seek(SeekFrom::Start(0))
            .and_then(|_| file.write_all(header.as_bytes()))
            .and_then(|_| file.flush())
            .map_err(|e| io("write", e))?;
        return Ok(file);
    }
    let text = std::str::from_utf8(&bytes[..whole]).map_err(|_| Refusal::NotText)?;
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or_default();
    if first != header {
        return Err(Refusal::OtherHeader(first.trim_end().to_string()));
    }
    for (i, line) in lines.enumerate() {
        row(i + 2, line.trim_end_matches(['\n', '\r'])).map_err(Refusal::Row)?;
    }
    if whole < bytes.len() {
        file.set_len(whole as u64)
            .map_err(|e| io("drop the partial last line of", e))?;
    }
    file.seek(SeekFrom::End(0)).map_err(|e| io("write", e))?;
    Ok(file)
}

/// Open the sweep's output for appending (creating its folder), and return
/// the grid points it already holds.
pub(crate) fn prepare_output(
    path: &Path,
    header: &str,
    n_axes: usize,
) -> Result<(File, HashSet<Point>), String> {
    let shown = path.display();
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create the folder {}: {e}", dir.display()))?;
    }
    let n_cols = n_axes + measure_columns().len();
    let mut done = HashSet::new();
    let file = open_appending(path, header, |at, body| {
        if body.is_empty() {
            return Ok(());
        }
        let fields = split_csv_line(body);
        if fields.len() != n_cols {
            return Err(format!(
                "{shown}:{at}: a row with {} columns instead of {n_cols}; the file was edited or is not from this sweep",
                fields.len()
            ));
        }
        done.insert(fields[..n_axes].to_vec());
        Ok(())
    })
    .map_err(|r| match r {
        Refusal::Io(m) | Refusal::Row(m) => m,
        Refusal::Foreign(start) => format!(
            "{shown} exists and is not a sweep file of this grid (it starts `{}`); choose another output or remove it",
            start.chars().take(120).collect::<String>()
        ),
        Refusal::NotText => {
            format!("{shown} is not a text file; choose another output or remove it")
        }
        Refusal::OtherHeader(first) => format!(
            "{shown} has another header than this sweep:\n  file:  {first}\n  sweep: {}\nthe grid names must be the same, in the same order; choose another output or remove it",
            header.trim_end()
        ),
    })?;
    Ok((file, done))
}
