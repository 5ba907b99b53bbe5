//! The sweep's output file, resumed: its header checked, a torn last line
//! dropped, the grid points it already holds read back.

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::sweep::csv::{measure_columns, one_line, split_csv_line};
use crate::sweep::grid::Point;

/// Open the output for appending: create it with its header, or check the
/// header of an existing file, drop a partial last line, and return the
/// grid points it already holds.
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
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| format!("cannot open {shown}: {e}"))?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {shown}: {e}"))?;
    let mut done = HashSet::new();
    // Everything up to the last newline is whole; what follows is a torn row.
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if whole == 0 {
        // Empty, or only a torn header: start afresh if it is ours.
        if !header.as_bytes().starts_with(&bytes) {
            return Err(format!(
                "{shown} exists and is not a sweep file of this grid (it starts `{}`); choose another output or remove it",
                one_line(&String::from_utf8_lossy(&bytes))
                    .chars()
                    .take(120)
                    .collect::<String>()
            ));
        }
        file.set_len(0)
            .map_err(|e| format!("cannot truncate {shown}: {e}"))?;
        file.seek(SeekFrom::Start(0))
            .map_err(|e| format!("cannot write {shown}: {e}"))?;
        file.write_all(header.as_bytes())
            .map_err(|e| format!("cannot write {shown}: {e}"))?;
        return Ok((file, done));
    }
    let text = std::str::from_utf8(&bytes[..whole])
        .map_err(|_| format!("{shown} is not a text file; choose another output or remove it"))?;
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or_default();
    if first != header {
        return Err(format!(
            "{shown} has another header than this sweep:\n  file:  {}\n  sweep: {}\nthe grid names must be the same, in the same order; choose another output or remove it",
            first.trim_end(),
            header.trim_end()
        ));
    }
    let n_cols = n_axes + measure_columns().len();
    for (i, line) in lines.enumerate() {
        let body = line.trim_end_matches(['\n', '\r']);
        if body.is_empty() {
            continue;
        }
        let fields = split_csv_line(body);
        if fields.len() != n_cols {
            return Err(format!(
                "{shown}:{}: a row with {} columns instead of {n_cols}; the file was edited or is not from this sweep",
                i + 2,
                fields.len()
            ));
        }
        done.insert(fields[..n_axes].to_vec());
    }
    if whole < bytes.len() {
        file.set_len(whole as u64)
            .map_err(|e| format!("cannot drop the partial last line of {shown}: {e}"))?;
    }
    file.seek(SeekFrom::End(0))
        .map_err(|e| format!("cannot write {shown}: {e}"))?;
    Ok((file, done))
}
