//! One writer per run folder: a lock file that names its holder.
//!
//! `FOLDER/.tsl.lock` holds the holder's pid, the start time of that process (so a pid reused by
//! another process after a crash is not taken for the holder) and its command. It is made with
//! `create_new`, so of two processes that start together exactly one gets it; it is removed when
//! the [`FolderLock`] is dropped (return, error, panic); a lock whose process is gone (killed,
//! crashed) is taken over, and the temporaries a killed writer left behind are removed.
//!
//! A holder can lend its lock to its own child processes ([`FolderLock::lend`]): a child that
//! finds the lock held by its parent, and the lent holder line in [`LENT_LOCK_ENV`], writes under
//! it without taking it over or releasing it (`tsl run` trains its students so).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{ArtifactError, temporary_owner};

/// The name of the lock file inside a run folder.
pub const LOCK_FILE: &str = ".tsl.lock";

/// The environment variable through which a holder lends its lock to its children (the lock
/// file's line; see [`FolderLock::lend`]).
pub const LENT_LOCK_ENV: &str = "TSL_LENT_LOCK";

/// Held while a command writes into a run folder.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    mine: String,
    /// Lent by the parent process: used, never released.
    lent: bool,
}

/// This process's start time in clock ticks since boot (field 22 of `/proc/PID/stat`); `None`
/// where there is no `/proc`, no such process, or only its zombie (ended, not yet reaped).
fn start_time(pid: u32) -> Option<String> {
    let fields = stat_fields(pid)?;
    if fields.starts_with('Z') {
        return None;
    }
    fields.split_whitespace().nth(19).map(str::to_string)
}

/// The fields of `/proc/PID/stat` from the state (field 3) on. The command name (field 2) is in
/// parentheses and may hold spaces, so they are counted from after it.
fn stat_fields(pid: u32) -> Option<String> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    Some(stat[stat.rfind(')')? + 2..].to_string())
}

/// Whether the process that wrote `holder` (`pid start command`) still runs. Without `/proc`
/// every holder is taken to be alive.
fn alive(holder: &str) -> bool {
    let mut words = holder.split_whitespace();
    let (Some(pid), Some(start)) = (words.next().and_then(|p| p.parse::<u32>().ok()), words.next()) else {
        return false; // not a lock this program wrote: a half-written one, take it over
    };
    if !Path::new("/proc/self/stat").exists() {
        return true;
    }
    start_time(pid).is_some_and(|s| s == start)
}

impl FolderLock {
    /// Takes the lock of `folder` (created if missing) for `command`, or says who holds it.
    pub fn acquire(folder: &Path, command: &str) -> Result<Self, ArtifactError> {
        std::fs::create_dir_all(folder).map_err(|source| ArtifactError::Io { path: folder.to_path_buf(), source })?;
        let path = folder.join(LOCK_FILE);
        if std::env::var_os(LENT_LOCK_ENV).is_some() {
            // A child of a lending run never takes a lock of its own: once the run has ended,
            // its lock is stale, and taking it over would let the child write on alone.
            let holder = std::fs::read_to_string(&path).unwrap_or_default();
            if lent_to_this_process(&holder) {
                return Ok(Self { path, mine: holder, lent: true });
            }
            return Err(ArtifactError::invalid(
                folder,
                LOCK_FILE,
                format!("{LENT_LOCK_ENV} is set, but the process that lent its lock no longer holds it"),
            ));
        }
        let pid = std::process::id();
        let mine = format!("{pid} {} {command}", start_time(pid).unwrap_or_else(|| "0".into()));
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    file.write_all(mine.as_bytes())
                        .map_err(|source| ArtifactError::Io { path: path.clone(), source })?;
                    sweep_temporaries(folder);
                    return Ok(Self { path, mine, lent: false });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    if alive(&holder) {
                        let mut words = holder.splitn(3, ' ');
                        let (pid, _, command) = (words.next(), words.next(), words.next());
                        return Err(ArtifactError::invalid(
                            folder,
                            LOCK_FILE,
                            format!(
                                "the folder is busy: process {} runs `tsl {}`; wait for it, or use another --out",
                                pid.unwrap_or("?"),
                                command.unwrap_or("?")
                            ),
                        ));
                    }
                    // The holder is gone: its lock is stale. Only one of two processes that both
                    // saw it removes this very file; the other's create_new then fails again.
                    let _ = std::fs::remove_file(&path);
                }
                Err(source) => return Err(ArtifactError::Io { path, source }),
            }
        }
        Err(ArtifactError::invalid(folder, LOCK_FILE, "the folder is busy: another process took the lock just now"))
    }

    /// The environment entry that lets this process's children write into the folder under
    /// this lock: set it on a child and the child's [`acquire`](Self::acquire) shares the lock.
    pub fn lend(&self) -> (&'static str, String) {
        (LENT_LOCK_ENV, self.mine.clone())
    }
}

/// Whether `holder` is this process's parent, alive, and lent its lock to it through
/// [`LENT_LOCK_ENV`]. All three are needed, so no unrelated process shares a lock.
fn lent_to_this_process(holder: &str) -> bool {
    let lent = std::env::var(LENT_LOCK_ENV).is_ok_and(|line| line == holder);
    let parent = holder.split_whitespace().next().and_then(|p| p.parse::<u32>().ok());
    lent && parent.is_some() && parent == parent_pid() && alive(holder)
}

#[cfg(unix)]
fn parent_pid() -> Option<u32> {
    Some(std::os::unix::process::parent_id())
}

/// Without a parent id to check, a lent lock is never shared (`tsl run --jobs 1` needs none).
#[cfg(not(unix))]
fn parent_pid() -> Option<u32> {
    None
}

/// Removes the temporaries (`NAME.PID.tmp`, see [`write_atomic`](crate::write_atomic)) that a
/// killed writer left in `folder` and below. Only the lock's holder writes there, so every other
/// process's temporary is dead.
fn sweep_temporaries(folder: &Path) {
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            sweep_temporaries(&path);
        } else if temporary_owner(&entry.file_name().to_string_lossy()).is_some_and(|pid| pid != std::process::id()) {
            let _ = std::fs::remove_file(&path);
        }
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Only our own lock is removed (not one another process took over meanwhile, nor the
        // parent's that this process borrowed).
        if !self.lent && std::fs::read_to_string(&self.path).is_ok_and(|h| h == self.mine) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("tsl-lock-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn one_holder_at_a_time_and_the_lock_goes_with_it() {
        let dir = folder("one");
        let lock = FolderLock::acquire(&dir, "transfer --student 4r").unwrap();
        let err = FolderLock::acquire(&dir, "eval").unwrap_err().to_string();
        assert!(err.contains(".tsl.lock") && err.contains(&format!("process {}", std::process::id())), "{err}");
        assert!(err.contains("runs `tsl transfer --student 4r`"), "{err}");
        drop(lock);
        assert!(!dir.join(LOCK_FILE).exists());
        let _again = FolderLock::acquire(&dir, "eval").unwrap();
    }

    #[test]
    fn a_dead_holders_lock_is_taken_over() {
        let dir = folder("stale");
        std::fs::create_dir_all(&dir).unwrap();
        // A process that has ended: its pid no longer has this start time.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        std::fs::write(dir.join(LOCK_FILE), format!("{pid} 1 run")).unwrap();
        let lock = FolderLock::acquire(&dir, "run").unwrap();
        assert!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap().starts_with(&std::process::id().to_string()));
        drop(lock);
        // The temporaries a killed writer left are swept when the lock is taken; other files stay.
        std::fs::create_dir_all(dir.join("teacher")).unwrap();
        std::fs::write(dir.join("teacher/teacher.json.4242.tmp"), "half").unwrap();
        std::fs::write(dir.join("teacher/teacher.json"), "{}").unwrap();
        drop(FolderLock::acquire(&dir, "run").unwrap());
        assert!(!dir.join("teacher/teacher.json.4242.tmp").exists() && dir.join("teacher/teacher.json").exists());
        // So is the lock of a process that has ended but is not reaped yet (a zombie).
        let mut zombie = std::process::Command::new("true").spawn().unwrap();
        let start = loop {
            let fields = stat_fields(zombie.id()).unwrap();
            if fields.starts_with('Z') {
                break fields.split_whitespace().nth(19).unwrap().to_string();
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        std::fs::write(dir.join(LOCK_FILE), format!("{} {start} run", zombie.id())).unwrap();
        drop(FolderLock::acquire(&dir, "run").unwrap());
        zombie.wait().unwrap();
        // A half-written lock (no pid) is stale too.
        std::fs::write(dir.join(LOCK_FILE), "").unwrap();
        assert!(FolderLock::acquire(&dir, "run").is_ok());
    }
}
