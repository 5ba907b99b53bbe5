//! When must the equations be derived again, and who may run Symbolica.
//!
//! The **stamp** of a generated model is a hash of everything its text
//! depends on: the spec text, every source file of the generator and of the
//! spec loader (found on disk, so a new file cannot be forgotten), their
//! manifests, and the versions of the Symbolica crates in `Cargo.lock`. The
//! build script of `boxfish-generated` compares it with the stamp in the
//! committed copy's header and uses the copy when they agree; only a stale
//! stamp starts the generator (and so compiles and runs Symbolica).
//!
//! The **lock** serialises Symbolica runs of one user: its free mode allows
//! one running instance per user, so a second build waits instead of failing.

use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};

/// Folders (relative to the workspace root) whose files are the generator's
/// source, searched recursively.
pub const SOURCE_DIRS: &[&str] = &["codegen/src", "codegen/stamp/src", "model-spec/src"];

/// Single files that belong to the generator's source.
pub const SOURCE_FILES: &[&str] = &[
    "codegen/Cargo.toml",
    "codegen/stamp/Cargo.toml",
    "model-spec/Cargo.toml",
];

/// The crates whose version decides what the generator computes.
pub const CAS_CRATES: &[&str] = &["symbolica", "numerica", "graphica"];

/// FNV-1a, 64 bit: stable across Rust releases (std's hasher is not).
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Hash a length-prefixed field, so that `("ab", "c")` and `("a", "bc")`
    /// differ.
    pub fn field(&mut self, bytes: &[u8]) {
        self.write(&(bytes.len() as u64).to_le_bytes());
        self.write(bytes);
    }

    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// Every file the fingerprint covers, relative to `root`, sorted.
pub fn source_files(root: &Path) -> io::Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = SOURCE_FILES.iter().map(PathBuf::from).collect();
    for dir in SOURCE_DIRS {
        collect(root, Path::new(dir), &mut out)?;
    }
    out.sort();
    out.dedup();
    Ok(out)
}

fn collect(root: &Path, rel: &Path, out: &mut Vec<PathBuf>) -> io::Result<()> {
    for entry in std::fs::read_dir(root.join(rel))? {
        let entry = entry?;
        let name = PathBuf::from(entry.file_name());
        let child = rel.join(&name);
        if entry.file_type()?.is_dir() {
            collect(root, &child, out)?;
        } else if name.extension().is_some_and(|e| e == "rs" || e == "toml") {
            out.push(child);
        }
    }
    Ok(())
}

/// The `name version` lines of the CAS crates in `Cargo.lock`.
pub fn cas_versions(lock_text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut name: Option<&str> = None;
    for line in lock_text.lines() {
        let line = line.trim();
        if line == "[[package]]" {
            name = None;
        } else if let Some(n) = line.strip_prefix("name = ") {
            name = Some(n.trim_matches('"'));
        } else if let Some(v) = line.strip_prefix("version = ")
            && let Some(n) = name.filter(|n| CAS_CRATES.contains(n))
        {
            out.push(format!("{n} {}", v.trim_matches('"')));
        }
    }
    out.sort();
    out
}

/// The fingerprint of the generator as it is on disk under the workspace
/// `root`: its sources, manifests and CAS versions.
pub fn generator_fingerprint(root: &Path) -> io::Result<u64> {
    let mut h = Fnv::default();
    for rel in source_files(root)? {
        let text = std::fs::read(root.join(&rel))?;
        // Separators as `/` so the stamp is the same on every platform.
        h.field(rel.to_string_lossy().replace('\\', "/").as_bytes());
        h.field(&text);
    }
    let lock = std::fs::read_to_string(root.join("Cargo.lock"))?;
    for v in cas_versions(&lock) {
        h.field(v.as_bytes());
    }
    Ok(h.finish())
}

/// The stamp of one spec under one generator fingerprint.
pub fn stamp(spec_text: &str, fingerprint: u64) -> String {
    let mut h = Fnv::default();
    h.field(spec_text.as_bytes());
    h.write(&fingerprint.to_le_bytes());
    format!("{:016x}", h.finish())
}

/// The header line that carries a stamp in every generated Rust module.
pub fn stamp_line(stamp: &str) -> String {
    format!("// stamp: {stamp}")
}

/// Whether the Rust module at `path` carries `stamp` in its header.
pub fn has_stamp(path: &Path, stamp: &str) -> bool {
    let line = stamp_line(stamp);
    std::fs::read_to_string(path)
        .map(|t| t.lines().take(3).any(|l| l == line))
        .unwrap_or(false)
}

/// The per-user lock file around Symbolica runs, in the temp folder.
pub fn lock_path() -> PathBuf {
    std::env::temp_dir().join(format!("boxfish-symbolica-{}.lock", user_id()))
}

/// The numeric user id on Unix (from /proc, no libc needed), else the login
/// name, else `user`.
fn user_id() -> String {
    if let Ok(status) = std::fs::read_to_string("/proc/self/status")
        && let Some(uid) = status
            .lines()
            .find_map(|l| l.strip_prefix("Uid:"))
            .and_then(|r| r.split_whitespace().next())
    {
        return uid.to_string();
    }
    ["USER", "USERNAME", "LOGNAME"]
        .iter()
        .find_map(|k| std::env::var(k).ok().filter(|v| !v.is_empty()))
        .unwrap_or_else(|| "user".into())
}

/// The held lock; dropping it releases it.
pub struct SymbolicaLock {
    _file: File,
}

/// Take the per-user Symbolica lock, calling `on_wait` once if another
/// process holds it (then blocking until it is free).
pub fn lock_symbolica(on_wait: impl FnOnce(&Path)) -> io::Result<SymbolicaLock> {
    let path = lock_path();
    let file = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            on_wait(&path);
            file.lock()?;
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(e),
    }
    Ok(SymbolicaLock { _file: file })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cas_versions_reads_only_the_cas_crates() {
        let lock = "[[package]]\nname = \"syn\"\nversion = \"2.0.1\"\n\n\
                    [[package]]\nname = \"symbolica\"\nversion = \"3.0.0\"\nsource = \"x\"\n\n\
                    [[package]]\nname = \"numerica\"\nversion = \"3.0.0\"\n";
        assert_eq!(cas_versions(lock), ["numerica 3.0.0", "symbolica 3.0.0"]);
    }

    #[test]
    fn stamp_depends_on_spec_and_fingerprint() {
        assert_ne!(stamp("a", 1), stamp("b", 1));
        assert_ne!(stamp("a", 1), stamp("a", 2));
        assert_eq!(stamp("a", 1), stamp("a", 1));
        assert_eq!(stamp("a", 1).len(), 16);
    }

    #[test]
    fn fingerprint_covers_every_generator_file_on_disk() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let files = source_files(&root).unwrap();
        for must in [
            "codegen/src/lib.rs",
            "codegen/src/derive/closed_form.rs",
            "model-spec/src/lib.rs",
            "codegen/stamp/src/lib.rs",
            "codegen/Cargo.toml",
        ] {
            assert!(
                files.iter().any(|f| f == Path::new(must)),
                "{must} missing from {files:?}"
            );
        }
        // Every .rs file under codegen/src is covered, found by listing.
        let listed = std::fs::read_dir(root.join("codegen/src")).unwrap().count();
        let covered = files
            .iter()
            .filter(|f| f.starts_with("codegen/src"))
            .count();
        assert!(covered >= listed);
    }

    #[test]
    fn a_changed_source_changes_the_fingerprint() {
        let dir = std::env::temp_dir().join(format!("boxfish-stamp-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for d in SOURCE_DIRS {
            std::fs::create_dir_all(dir.join(d)).unwrap();
        }
        for f in SOURCE_FILES {
            std::fs::write(dir.join(f), "[package]").unwrap();
        }
        std::fs::write(dir.join("Cargo.lock"), "").unwrap();
        std::fs::write(dir.join("codegen/src/lib.rs"), "fn a() {}").unwrap();
        let before = generator_fingerprint(&dir).unwrap();
        // A new file nobody listed anywhere still counts.
        std::fs::create_dir_all(dir.join("codegen/src/new")).unwrap();
        std::fs::write(dir.join("codegen/src/new/mod.rs"), "").unwrap();
        let added = generator_fingerprint(&dir).unwrap();
        assert_ne!(before, added);
        std::fs::write(
            dir.join("Cargo.lock"),
            "[[package]]\nname = \"symbolica\"\nversion = \"3.0.1\"\n",
        )
        .unwrap();
        assert_ne!(added, generator_fingerprint(&dir).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
