//! Files that are either complete or absent: [`write_atomically`] writes
//! through a temporary file renamed into place; [`beside`] names the files
//! that go with an output.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

/// Write a file through a temporary file in the same folder, renamed into
/// place only when `write` succeeded: `path` is never left half-written,
/// and an existing file there survives a failed write.
pub fn write_atomically<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("`{}` is not a file path", path.display()),
            )
        })?
        .to_string_lossy()
        .into_owned();
    let (tmp, file) = create_temporary(&dir, &name)?;
    let result = (|| {
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn create_temporary(dir: &Path, name: &str) -> io::Result<(PathBuf, File)> {
    let pid = std::process::id();
    for k in 0..1000u32 {
        let tmp = dir.join(format!(".{name}.{pid}.{k}.tmp"));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!(
            "cannot create a temporary file beside {name} in {}",
            dir.display()
        ),
    ))
}

/// `DIR/STEM.SUFFIX` beside `path` (`run.csv` -> `run.partial.csv` for suffix `partial.csv`).
pub fn beside(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    path.with_file_name(format!("{stem}.{suffix}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn atomic_write_replaces_only_on_success() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join("a.txt");
        write_atomically(&path, |w| w.write_all(b"first")).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "first");
        let err = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("boom"))
        });
        assert!(err.is_err());
        assert_eq!(
            fs::read_to_string(&path).unwrap(),
            "first",
            "a failed write must not touch the file"
        );
        let leftovers: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            leftovers.len(),
            1,
            "temporary file left behind: {leftovers:?}"
        );
        assert!(write_atomically(&dir.join("missing").join("b.txt"), |_| Ok(())).is_err());
    }

    #[test]
    fn beside_names() {
        assert_eq!(
            beside(Path::new("out/run.csv"), "partial.csv"),
            PathBuf::from("out/run.partial.csv")
        );
        assert_eq!(
            beside(Path::new("run"), "scenario.toml"),
            PathBuf::from("run.scenario.toml")
        );
    }
}
