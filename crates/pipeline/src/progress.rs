//! Progress bars for long work, drawn on stderr only when it is a terminal.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tsl_models::Progress;

/// An indicatif bar per training run: step, loss, rate and time left.
#[derive(Clone)]
pub struct Bars {
    bar: Option<ProgressBar>,
    visible: bool,
}

impl Bars {
    /// Bars that draw only when stderr is a terminal (quiet in CI logs and pipes).
    pub fn new() -> Self {
        Self { bar: None, visible: std::io::stderr().is_terminal() }
    }

    /// A bar for work that is not a training loop (expert rollouts, evaluation).
    pub fn task(&self, label: &str, total: u64) -> ProgressBar {
        let bar = self.make(total);
        bar.set_style(
            ProgressStyle::with_template("{prefix:>16} [{bar:30}] {pos}/{len} {per_sec} eta {eta}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        bar
    }

    fn make(&self, total: u64) -> ProgressBar {
        let target = if self.visible { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        ProgressBar::with_draw_target(Some(total), target)
    }
}

impl Default for Bars {
    fn default() -> Self {
        Self::new()
    }
}

impl Progress for Bars {
    fn begin(&mut self, label: &str, total: usize) {
        let bar = self.make(total as u64);
        bar.set_style(
            ProgressStyle::with_template("{prefix:>16} [{bar:30}] {pos}/{len} loss {msg} {per_sec} eta {eta}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        self.bar = Some(bar);
    }

    fn step(&mut self, step: usize, loss: f64) {
        if let Some(bar) = &self.bar {
            bar.set_position(step as u64 + 1);
            if step.is_multiple_of(10) {
                bar.set_message(format!("{loss:.3e}"));
            }
        }
    }

    fn end(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
