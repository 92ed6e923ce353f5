//! Keeping the best policy of a run, not the last: every `every` updates the run's deterministic
//! agent is scored on a fixed set of whole games, the point goes into the run's evaluation curve,
//! and a score above every earlier one is saved as the run's best checkpoint. A run may stop once
//! a score reaches `target`.
//!
//! Why: PPO's last policy is a draw. The same settings give strong and weak experts by seed, and
//! a policy past its best point is not kept (docs/method.md, "The expert").

use std::path::PathBuf;

use super::{Agent, Ppo};
use crate::PpoError;
use crate::checkpoint::EvalPoint;

/// How a run chooses the policy it keeps.
pub struct Selection<'a> {
    /// Updates between two evaluations (the run's last update is always evaluated).
    pub every: usize,
    /// Stop the run once a score reaches this.
    pub target: Option<f64>,
    /// Where the best policy so far is written (a whole checkpoint, as [`crate::Ppo::save`]).
    pub best_path: PathBuf,
    /// Scores a deterministic agent, e.g. its mean return over fixed whole games.
    pub score: Box<dyn FnMut(&Agent) -> f64 + Send + 'a>,
}

/// The index of the best point of `curve`: the highest score, the earliest of equal ones; a NaN
/// score is never the best. `None` for a curve without a finite score.
pub fn best_point(curve: &[EvalPoint]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, point) in curve.iter().enumerate() {
        if point.score.is_nan() {
            continue;
        }
        if best.is_none_or(|b| point.score > curve[b].score) {
            best = Some(i);
        }
    }
    best
}

/// Whether `curve` has reached `target` (a run that has stops training).
pub fn reached(curve: &[EvalPoint], target: Option<f64>) -> bool {
    target.is_some_and(|t| best_point(curve).is_some_and(|b| curve[b].score >= t))
}

impl Ppo {
    /// Scores the current policy, adds the point to the evaluation curve and, when it is the best
    /// so far, saves the policy to the selection's best checkpoint.
    pub(super) fn evaluate_for(&mut self, selection: &mut Selection) -> Result<(), PpoError> {
        let score = (selection.score)(&self.agent());
        self.evaluations.push(EvalPoint { update: self.updates, env_steps: self.env_steps, score });
        let best = best_point(&self.evaluations);
        if best == Some(self.evaluations.len() - 1) {
            self.save(&selection.best_path)?;
        }
        Ok(())
    }
}

/// The progress line's part for an evaluation curve: its last score and its best.
pub(super) fn eval_status(curve: &[EvalPoint]) -> String {
    match (curve.last(), best_point(curve)) {
        (Some(last), Some(best)) => format!(" eval {:.1} (best {:.1})", last.score, curve[best].score),
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(scores: &[f64]) -> Vec<EvalPoint> {
        scores.iter().enumerate().map(|(i, &score)| EvalPoint { update: 10 * i, env_steps: 100 * i, score }).collect()
    }

    /// A curve that peaks and falls keeps its peak, not its last point; ties keep the earliest,
    /// and NaN is skipped.
    #[test]
    fn the_best_point_is_the_peak_not_the_last() {
        assert_eq!(best_point(&curve(&[1.0, 5.0, 9.0, 3.0, 2.0])), Some(2));
        assert_eq!(best_point(&curve(&[4.0, 7.0, 7.0, 1.0])), Some(1));
        assert_eq!(best_point(&curve(&[f64::NAN, 2.0, f64::NAN])), Some(1));
        assert_eq!(best_point(&curve(&[f64::NAN])), None);
        assert_eq!(best_point(&[]), None);
    }

    #[test]
    fn a_target_is_reached_by_any_point() {
        let c = curve(&[1.0, 8.0, 3.0]);
        assert!(reached(&c, Some(8.0)));
        assert!(!reached(&c, Some(8.5)));
        assert!(!reached(&c, None));
    }
}
