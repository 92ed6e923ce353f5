//! Progress bars for long work, drawn on stderr only when it is a terminal.

use std::io::IsTerminal;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use tsl_models::Progress;

/// An indicatif bar per training run: step, loss, rate and time left. Clones share one
/// [`MultiProgress`], so work at once (a direct VAE's training beside the spinners of the
/// students' child processes in `tsl run`) draws one line each.
#[derive(Clone)]
pub struct Bars {
    lines: MultiProgress,
    bar: Option<ProgressBar>,
    visible: bool,
    /// The loop reports its own status line (PPO's return), so the bar stops showing the loss.
    has_status: bool,
    /// Without a terminal, status lines go to stderr as plain lines, at most one per
    /// [`STATUS_EVERY`], so that logs of long runs show progress.
    last_status: Option<std::time::Instant>,
}

const STATUS_EVERY: std::time::Duration = std::time::Duration::from_secs(30);

impl Bars {
    /// Bars that draw only when stderr is a terminal (quiet in CI logs and pipes).
    pub fn new() -> Self {
        let visible = std::io::stderr().is_terminal();
        let target = if visible { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        Self {
            lines: MultiProgress::with_draw_target(target),
            bar: None,
            visible,
            has_status: false,
            last_status: None,
        }
    }

    /// A message for the person running the command (a resumed checkpoint, a figure left out):
    /// the one way library code speaks to the terminal, printed above any bar, never behind a
    /// bar's or the `tsl play` UI's back.
    pub fn note(&self, message: &str) {
        if !self.visible || self.lines.println(message).is_err() {
            eprintln!("{message}");
        }
    }

    /// A bar for work that is not a training loop (expert rollouts, evaluation).
    pub fn task(&self, label: &str, total: u64) -> ProgressBar {
        self.make(label, total, "")
    }

    /// A spinner with the time so far, for work done elsewhere (a student's child process).
    pub fn spinner(&self, label: &str) -> ProgressBar {
        let bar = self.lines.add(ProgressBar::new_spinner());
        bar.set_style(ProgressStyle::with_template("{prefix:>16} {spinner} {elapsed}").expect("valid template"));
        bar.set_prefix(label.to_string());
        if self.visible {
            bar.enable_steady_tick(std::time::Duration::from_millis(200));
        }
        bar
    }

    /// A bar labelled `label`; `extra` goes between the counts and the rate.
    fn make(&self, label: &str, total: u64, extra: &str) -> ProgressBar {
        let bar = self.lines.add(ProgressBar::new(total));
        let template = format!("{{prefix:>16}} [{{bar:30}}] {{pos}}/{{len}} {extra}{{per_sec}} eta {{eta}}");
        bar.set_style(ProgressStyle::with_template(&template).expect("valid template").progress_chars("=> "));
        bar.set_prefix(label.to_string());
        bar
    }
}

impl Default for Bars {
    fn default() -> Self {
        Self::new()
    }
}

impl Progress for Bars {
    fn begin(&mut self, label: &str, total: usize) {
        self.bar = Some(self.make(label, total as u64, "{msg} "));
        self.has_status = false;
    }

    fn step(&mut self, step: usize, loss: f64) {
        if let Some(bar) = &self.bar {
            bar.set_position(step as u64 + 1);
            if !self.has_status && step.is_multiple_of(10) {
                bar.set_message(format!("loss {loss:.3e}"));
            }
        }
    }

    fn message(&mut self, message: &str) {
        if let Some(bar) = &self.bar {
            bar.set_message(message.to_string());
            self.has_status = true;
            if !self.visible && self.last_status.is_none_or(|t| t.elapsed() >= STATUS_EVERY) {
                let (pos, len) = (bar.position(), bar.length().unwrap_or(0));
                eprintln!("{} {pos}/{len}: {message}", bar.prefix());
                self.last_status = Some(std::time::Instant::now());
            }
        }
    }

    fn end(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
