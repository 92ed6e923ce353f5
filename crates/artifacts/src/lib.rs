//! Files that survive a crash and say what they hold.
//!
//! Every file `tsl` writes (datasets, checkpoints, summaries, figures) goes through
//! [`write_atomic`]: bytes land in a temporary sibling that is renamed over the target, so a crash
//! or a bad input never leaves a half-written file or destroys the previous one. Loaders use
//! [`read_json`] and [`check_field`], whose errors name the file and the field in one line.
//! [`content_hash`] fingerprints configs so an artifact records which config made it.
//! [`FolderLock`] keeps a run folder to one writing process at a time.
//! Depends on serde only.

mod lock;

pub use lock::{FolderLock, LOCK_FILE};

use std::fmt::Display;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ArtifactError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: not valid JSON for this file kind: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: cannot encode as JSON: {message}")]
    Encode { path: PathBuf, message: String },
    #[error("{path}: field `{field}` is {found}, expected {expected}")]
    Mismatch { path: PathBuf, field: String, found: String, expected: String },
    #[error("{path}: field `{field}`: {message}")]
    Invalid { path: PathBuf, field: String, message: String },
}

impl ArtifactError {
    pub fn invalid(path: &Path, field: &str, message: impl Display) -> Self {
        Self::Invalid { path: path.to_path_buf(), field: field.to_string(), message: message.to_string() }
    }

    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io { path: path.to_path_buf(), source }
    }
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> ArtifactError + '_ {
    move |source| ArtifactError::io(path, source)
}

/// The temporary sibling process `pid` writes `path` through: `NAME.PID.tmp`.
fn temporary_of(path: &Path, pid: u32) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{pid}.tmp"));
    path.with_file_name(name)
}

/// The process whose temporary (see [`temporary_of`]) the file `name` is, if it is one.
pub(crate) fn temporary_owner(name: &str) -> Option<u32> {
    name.strip_suffix(".tmp")?.rsplit('.').next()?.parse().ok()
}

/// Writes `bytes` to `path` through a temporary sibling and a rename; creates parent folders.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ArtifactError> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io_error(parent))?;
    }
    let tmp = temporary_of(path, std::process::id());
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io_error(path))
}

/// Pretty JSON, written atomically.
pub fn write_json_atomic<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), ArtifactError> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| ArtifactError::Encode { path: path.to_path_buf(), message: e.to_string() })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Reads a whole file; the error names it.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, ArtifactError> {
    std::fs::read(path).map_err(io_error(path))
}

/// Reads and parses JSON; the error names the file and what serde found wrong.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ArtifactError> {
    let bytes = read_bytes(path)?;
    serde_json::from_slice(&bytes)
        .map_err(|e| ArtifactError::Parse { path: path.to_path_buf(), message: e.to_string() })
}

/// Ok when `found == expected`; otherwise a one-line error naming the file and the field.
pub fn check_field<T: PartialEq + std::fmt::Debug>(
    path: &Path,
    field: &str,
    found: &T,
    expected: &T,
) -> Result<(), ArtifactError> {
    if found == expected {
        Ok(())
    } else {
        Err(ArtifactError::Mismatch {
            path: path.to_path_buf(),
            field: field.to_string(),
            found: format!("{found:?}"),
            expected: format!("{expected:?}"),
        })
    }
}

/// FNV-1a 64-bit of `bytes` as 16 hex digits: a stable fingerprint, not a security hash.
pub fn content_hash(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(bytes))
}

/// FNV-1a 64-bit of `bytes`, the number behind [`content_hash`].
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("tsl-artifacts-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = scratch("write");
        let path = dir.join("nested/file.json");
        write_json_atomic(&path, &serde_json::json!({"a": 1})).unwrap();
        write_json_atomic(&path, &serde_json::json!({"a": 2})).unwrap();
        let back: serde_json::Value = read_json(&path).unwrap();
        assert_eq!(back["a"], 2);
        let names: Vec<_> =
            std::fs::read_dir(path.parent().unwrap()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[test]
    fn failed_write_keeps_the_old_file() {
        let dir = scratch("keep");
        let path = dir.join("x.txt");
        write_atomic(&path, b"old").unwrap();
        // A directory in the way of the temporary name makes the write fail.
        let blocker = dir.join(format!("x.txt.{}.tmp", std::process::id()));
        std::fs::create_dir_all(blocker.join("inner")).unwrap();
        assert!(write_atomic(&path, b"new").is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
    }

    #[test]
    fn errors_name_file_and_field() {
        let p = Path::new("ckpt/teacher.json");
        let e = check_field(p, "robot", &"4r", &"5r").unwrap_err().to_string();
        assert!(e.contains("ckpt/teacher.json") && e.contains("`robot`") && e.contains("\"5r\""), "{e}");
        assert!(check_field(p, "dof", &5, &5).is_ok());
        let missing = read_json::<serde_json::Value>(Path::new("/nonexistent/f.json")).unwrap_err().to_string();
        assert!(missing.contains("/nonexistent/f.json"), "{missing}");
    }

    #[test]
    fn hash_is_stable_and_sensitive() {
        assert_eq!(content_hash(b""), "cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "af63dc4c8601ec8c");
        assert_ne!(content_hash(b"seed = 1"), content_hash(b"seed = 2"));
    }
}
