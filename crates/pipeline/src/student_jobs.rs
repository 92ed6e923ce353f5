//! The students of `tsl run` side by side, each in a child `tsl transfer` process.
//!
//! One transfer's small steps keep about one core busy, so on 2 cores the two students
//! train at once, about as fast each as alone, while the parent trains the direct VAEs (the
//! timings are in docs/history). They do so in
//! processes of their own, not on threads, because Burn's random stream (weight inits, a
//! checkpoint's placeholder weights) is one per process: on two threads of one process each
//! student's weights depended on when the other drew, and in CI a student trained beside another
//! differed from the same student trained alone. A child process *is* the student that
//! `tsl transfer --student NAME` makes alone, byte for byte.
//!
//! A child writes under the parent's folder lock (lent through the environment), reports on
//! stderr, which the parent relays line by line, and exits when its stdin closes, so that no
//! student trains on after a killed `tsl run`.

use std::io::{BufRead as _, BufReader, Read as _};
use std::path::PathBuf;
use std::process::{Child, ChildStderr, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use anyhow::{Context as _, Result, bail};
use indicatif::ProgressBar;

use crate::context::Context;
use crate::settings::RunSettings;

/// Set on every child: it then exits as soon as its parent does (see [`exit_with_parent`]).
const EXIT_WITH_PARENT_ENV: &str = "TSL_EXIT_WITH_PARENT";

/// Where a task's `tsl run` trains its students.
pub enum StudentJobs {
    /// One after the other in this process (library callers).
    InTurn,
    /// Side by side, up to `at_once` at a time, each as `exe transfer --student NAME` (`exe`:
    /// the `tsl` binary), with `env` set on every child: the folder lock that the parent lends
    /// ([`tsl_artifacts::FolderLock::lend`]).
    Processes { exe: PathBuf, env: Vec<(String, String)>, at_once: usize },
}

/// A student's `tsl transfer` running as a child; killed if dropped before it is waited for.
pub struct StudentProcess {
    name: String,
    child: Option<Child>,
    /// Held open while the child runs: [`Child::wait`] would close it, and the child exits when
    /// it closes.
    _stdin: ChildStdin,
    relay: Option<JoinHandle<String>>,
    spinner: ProgressBar,
}

impl StudentProcess {
    /// Starts `exe transfer --student name` on the run's config, folder, seed and device.
    pub fn spawn<C: RunSettings>(
        ctx: &Context<C>,
        exe: &std::path::Path,
        env: &[(String, String)],
        name: &str,
    ) -> Result<Self> {
        let mut command = Command::new(exe);
        command
            .arg("transfer")
            .args(["--student", name])
            .arg("--config")
            .arg(&ctx.config.path)
            .arg("--out")
            .arg(ctx.dir.root())
            .args(["--seed", &ctx.seed.to_string(), "--device", ctx.device_kind.name()])
            .envs(env.iter().map(|(k, v)| (k, v)))
            .env(EXIT_WITH_PARENT_ENV, "1")
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = command.spawn().with_context(|| format!("student {name}: starting {}", exe.display()))?;
        let stdin = child.stdin.take().expect("stdin is piped");
        let stderr = child.stderr.take().expect("stderr is piped");
        let bars = ctx.bars.clone();
        let prefix = name.to_string();
        let relay = std::thread::spawn(move || relay_lines(stderr, &bars, &prefix));
        let spinner = ctx.bars.spinner(&format!("transfer {name}"));
        Ok(Self { name: name.to_string(), child: Some(child), _stdin: stdin, relay: Some(relay), spinner })
    }

    /// Waits for the child; an error carries its last line (its one-line error).
    pub fn wait(mut self) -> Result<()> {
        let status = self.child.take().expect("waited once").wait()?;
        let last = self.relay.take().map(|r| r.join().unwrap_or_default()).unwrap_or_default();
        self.spinner.finish_and_clear();
        if !status.success() {
            let last = last.strip_prefix("error: ").unwrap_or(&last);
            bail!("student {} (`tsl transfer --student {}`, {status}): {last}", self.name, self.name);
        }
        Ok(())
    }
}

impl Drop for StudentProcess {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        self.spinner.finish_and_clear();
    }
}

/// Every student's transfer by `jobs`, and `side(name)` for each (a task's other per-student
/// work, such as a direct VAE), when `side_work` is set.
///
/// In turn: each student's transfer, then its side work. In processes: the students side by
/// side, `at_once` at a time, while this process does every student's side work beside the
/// first group. An error drops (kills) the children: their files are written whole or not at all.
pub fn train_students<C: RunSettings>(
    ctx: &Context<C>,
    jobs: &StudentJobs,
    students: &[String],
    transfer: impl Fn(&str) -> Result<()>,
    side_work: Option<&dyn Fn(&str) -> Result<()>>,
) -> Result<()> {
    match jobs {
        StudentJobs::InTurn => {
            for name in students {
                transfer(name)?;
                if let Some(side) = side_work {
                    side(name)?;
                }
            }
        }
        StudentJobs::Processes { exe, env, at_once } => {
            for (i, group) in students.chunks((*at_once).max(1)).enumerate() {
                let children =
                    group.iter().map(|name| StudentProcess::spawn(ctx, exe, env, name)).collect::<Result<Vec<_>>>()?;
                if let Some(side) = side_work.filter(|_| i == 0) {
                    for name in students {
                        side(name)?;
                    }
                }
                for child in children {
                    child.wait()?;
                }
            }
        }
    }
    Ok(())
}

/// Passes the child's stderr on as notes prefixed with its name, except an error line, which
/// [`StudentProcess::wait`] returns; returns the last line.
fn relay_lines(stderr: ChildStderr, bars: &crate::progress::Bars, name: &str) -> String {
    let mut last = String::new();
    for line in BufReader::new(stderr).lines().map_while(Result::ok) {
        if !line.starts_with("error: ") {
            bars.note(&format!("[{name}] {line}"));
        }
        last = line;
    }
    last
}

/// In a child started by [`StudentProcess::spawn`] (its environment says so): exits the process
/// as soon as stdin closes, which happens when the parent ends, however it ends. Elsewhere it
/// does nothing.
pub fn exit_with_parent() {
    if std::env::var_os(EXIT_WITH_PARENT_ENV).is_none() {
        return;
    }
    std::thread::spawn(|| {
        let mut sink = [0u8; 64];
        let mut stdin = std::io::stdin();
        while matches!(stdin.read(&mut sink), Ok(n) if n > 0) {}
        // Files are written to temporaries and renamed, so none is left half-written.
        std::process::exit(130);
    });
}
