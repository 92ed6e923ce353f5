//! The retargeter as a teacher of decoders (issue 40, step 3): games in which, at every state the
//! student is in, its label is the retargeter's action toward the frozen teacher's next strike.
//!
//! The teacher is reattached after every student contact (and whenever its strike passed
//! unmet): from the student's ball, its arm where its own play left it (or see [`Reattach`]), it
//! plays on under the game's codes to its next strike. The ball flies free until the student touches it, so that
//! strike stays the target of every step up to it. The student moves either by the labels
//! themselves (the reattached bound of `examples/retarget_bound.rs`) or by a decoder, whose
//! own states then get labels (the own-state rounds, DAgger).

use tsl_envs::{Arm, StepOutput, VecEnv};
use tsl_kinematics::PlanarChain;

use super::{Approach, Placement, RetargetArm, StrikeTarget};
use crate::assistive::agent::DecoderAgent;
use crate::env::{TennisEnv, TennisState};
use crate::transfer::BatPoint;
use crate::transfer::pairs::lead_posture;

/// What labels a game: the frozen teacher, its arm's chain and speed limit (rad/s), the
/// student's retargeter and the control period (s).
pub struct Reattached<'a> {
    pub teacher: &'a DecoderAgent,
    pub teacher_chain: &'a PlanarChain,
    pub teacher_speed: f64,
    pub arm: &'a RetargetArm,
    pub dt: f64,
    /// The path to each strike's placement.
    pub approach: Approach,
    /// Where and when the teacher is reattached.
    pub reattach: Reattach<'a>,
    /// A diagnostic, an oracle no deployed student has: each row's input (and the decoder's, when
    /// one moves the student) holds, after the code, the teacher's joints where it was reattached
    /// for the strike aimed at (with the teacher reattached after contacts).
    pub sees_teacher_arm: bool,
    /// Which of a strike's placements the labels may aim at (all of them where it keeps none): a
    /// family of postures, so that near states get near labels.
    pub keep: &'a (dyn Fn(&Placement) -> bool + Sync),
}

/// How the teacher takes the student's ball: after each student contact (or a strike's step
/// gone by) under the game's codes, with its arm where its own play left it or at the student's
/// posture carried onto it (`lead_posture`, the bats' tips); or at every step, at the carried
/// posture with the code held, so that a label depends only on the decoder's inputs.
#[derive(Debug, Clone, Copy)]
pub enum Reattach<'a> {
    OwnArm,
    CarriedAtContacts { student: &'a Arm, teacher: &'a Arm },
    CarriedEveryStep { student: &'a Arm, teacher: &'a Arm },
}

/// A labelled game: rows of decoder input (the code, then the student's joints and ball) and the
/// retargeter's action at each, and the game's wall contacts.
#[derive(Debug, Default, Clone)]
pub struct LabelledGame {
    pub inputs: Vec<f32>,
    pub actions: Vec<f32>,
    pub contacts: usize,
    pub steps: usize,
    /// The sum over labelled steps of the squared gap between the student's action (clamped to
    /// the limit) and the label: 0 when the labels move the student.
    pub squared_gap: f64,
}

impl Reattached<'_> {
    /// Plays one game from `serve`, the student starting at `student_start`, under `codes`
    /// (`latent` entries per step; the last repeats past the end). `student` moves the student,
    /// `None`: the labels do. Both envs hold one game.
    pub fn label_game(
        &self,
        envs: (&mut TennisEnv, &mut TennisEnv),
        serve: &TennisState,
        student_start: &[f64],
        codes: &[f32],
        student: Option<&DecoderAgent>,
    ) -> LabelledGame {
        let (teacher_env, student_env) = envs;
        let (latent, dof) = (self.teacher.latent_dim(), student_env.dof());
        let code = |step: usize| {
            let last = codes.len() / latent - 1;
            &codes[step.min(last) * latent..(step.min(last) + 1) * latent]
        };
        student_env.set_state(0, &TennisState { q: student_start.to_vec(), ..serve.clone() });
        let mut out = StepOutput::new(1, student_env.obs_dim());
        let mut game = LabelledGame::default();
        let mut teacher_arm = serve.q.clone();
        // The strike aimed at: its step in the game, and its placements.
        let mut aim: Option<(usize, Vec<Placement>)> = None;
        let mut aimed_from: Vec<f32> = vec![];
        loop {
            let (state, obs) = (student_env.state(0), student_env.observation(0));
            let z = code(state.steps);
            let every_step = matches!(self.reattach, Reattach::CarriedEveryStep { .. });
            if aim.is_none() || every_step {
                let carried = |student: &Arm, teacher: &Arm| lead_posture(student, &state.q, teacher, BatPoint::Tip).q;
                let strike = match self.reattach {
                    Reattach::CarriedEveryStep { student, teacher } => {
                        let synced = TennisState { q: carried(student, teacher), ..state.clone() };
                        self.next_strike(teacher_env, &synced, &|_| z).map(|(target, _)| (target, None))
                    }
                    own_or_carried => {
                        let q = match own_or_carried {
                            Reattach::CarriedAtContacts { student, teacher } => carried(student, teacher),
                            _ => teacher_arm.clone(),
                        };
                        aimed_from = q.iter().map(|v| *v as f32).collect();
                        let synced = TennisState { q, ..state.clone() };
                        let found = self.next_strike(teacher_env, &synced, &code);
                        if found.is_none() {
                            break;
                        }
                        found.map(|(target, after)| (target, Some(after)))
                    }
                };
                aim = strike.map(|(target, after)| {
                    if let Some(after) = after {
                        teacher_arm = after;
                    }
                    let all = self.arm.placements(&target);
                    let kept: Vec<Placement> = all.iter().filter(|p| (self.keep)(p)).cloned().collect();
                    (state.steps + target.step, if kept.is_empty() { all } else { kept })
                });
            }
            let label = aim.as_ref().and_then(|(at, placements)| {
                self.arm.step_toward(&state.q, placements, at - state.steps, self.approach, self.dt)
            });
            let label: Option<Vec<f32>> = label.map(|l| l.iter().map(|v| *v as f32).collect());
            let z: Vec<f32> = if self.sees_teacher_arm { [z, &aimed_from].concat() } else { z.to_vec() };
            let action = match student {
                Some(agent) => agent.act(&z, &obs),
                None => label.clone().unwrap_or_else(|| vec![0.0; dof]),
            };
            if let Some(label) = &label {
                game.inputs.extend_from_slice(&z);
                game.inputs.extend_from_slice(&obs[..dof + 4]);
                game.actions.extend_from_slice(label);
                let gap = |(a, l): (&f32, &f32)| f64::from(a.clamp(-1.0, 1.0) - l).powi(2);
                game.squared_gap += action.iter().zip(label).map(gap).sum::<f64>();
            }
            student_env.step(&action, &mut out);
            game.steps += 1;
            let info = &student_env.info()[0];
            game.contacts += usize::from(info.wall_contact.is_some());
            if out.terminated[0] || out.truncated[0] {
                break;
            }
            // A touch, or the strike's step gone by: the teacher is reattached.
            if info.bat_contact || aim.as_ref().is_some_and(|(at, _)| *at <= state.steps) {
                aim = None;
            }
        }
        game
    }

    /// The teacher from `synced` on to its next strike: the target (its step counted from
    /// `synced`) and the teacher's joints after that step; `None` when its game ends first.
    fn next_strike<'c>(
        &self,
        env: &mut TennisEnv,
        synced: &TennisState,
        code: &impl Fn(usize) -> &'c [f32],
    ) -> Option<(StrikeTarget, Vec<f64>)> {
        env.set_state(0, synced);
        let mut out = StepOutput::new(1, env.obs_dim());
        loop {
            let before = env.state(0);
            let actions = self.teacher.act(code(before.steps), &env.observation(0));
            env.step(&actions, &mut out);
            let speeds: Vec<f64> = actions.iter().map(|a| f64::from(a.clamp(-1.0, 1.0)) * self.teacher_speed).collect();
            if let Some(strike) = env.info()[0].bat_strike {
                let step = before.steps - synced.steps;
                let target = StrikeTarget::of_teacher(step, strike, self.teacher_chain, &before.q, &speeds);
                return Some((target, env.state(0).q));
            }
            if out.terminated[0] || out.truncated[0] {
                return None;
            }
        }
    }
}
