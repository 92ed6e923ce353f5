//! The live scene's frame of an arm task: a decoder D(z, q) moves an arm while a person holds z,
//! and the teacher can follow as a ghost from the same effector with the same z. The task gives
//! its arm's step, its start distribution, how an arm is put on another's effector, and its
//! picture ([`LiveArmTask`]); the frame holds the agents, the switches, the resets and the traces.

use serde::{Deserialize, Serialize};
use tsl_assist::{LiveInput, LiveScene, Picture, Solid, Window, agent_index, start_rng, tagged_state};
use tsl_models::DenseMlp;
use tsl_rng::Rng;

use crate::settings::{ArmBody, ArmEffector};

/// Effector points kept for the drawn trace.
pub const TRACE_LEN: usize = 400;

/// What an arm task gives the live frame. It is implemented by the task's region, which knows
/// the control period and the start distribution.
pub trait LiveArmTask: Clone + std::fmt::Debug + 'static {
    /// The arm's body (a planar chain, a spatial one with its limits); a switch hands its
    /// effector's target (a point, a gripper pose) to the next arm.
    type Arm: ArmEffector + Clone + std::fmt::Debug + 'static;
    /// An effector point as the trace draws it.
    type Point: Copy + std::fmt::Debug + PartialEq + 'static;

    /// The config's `task` value, which also tags the recorded state.
    const NAME: &'static str;

    /// The control period (s).
    fn dt(&self) -> f64;
    /// One control step of `arm` from `q` with the decoder's `action`, as in training.
    fn step(&self, arm: &Self::Arm, q: &mut [f64], action: &[f32]);
    fn point(arm: &Self::Arm, q: &[f64]) -> Self::Point;
    /// `arm`'s joints on `target`, as near as its IK goes.
    fn place(arm: &Self::Arm, target: &<Self::Arm as ArmEffector>::Target) -> Result<Vec<f64>, String>;
    /// A start of the teacher in the region: the joints of the arm in control (`None`: the
    /// teacher is) and of the teacher, on one effector.
    fn start(
        &self,
        teacher: &Self::Arm,
        active: Option<&Self::Arm>,
        rng: &mut Rng,
    ) -> Result<(Vec<f64>, Vec<f64>), String>;

    /// Which part of the world the scene is seen through.
    fn window(&self) -> Window;
    /// The scene now.
    fn picture(live: &ArmLive<Self>) -> Picture;
    /// The scene in 3-D, for a task whose arms are spatial.
    fn solid(_live: &ArmLive<Self>) -> Option<Solid> {
        None
    }
    /// The panel's numbers below the step and z.
    fn numbers(live: &ArmLive<Self>) -> Vec<String>;
}

/// A decoder and the arm of task `T` it moves.
#[derive(Debug, Clone)]
pub struct ArmAgent<T: LiveArmTask> {
    /// `teacher`, the student's name (`4r`, `ur5e`) or `random-NAME`.
    pub name: String,
    pub arm: T::Arm,
    pub decoder: DenseMlp,
}

impl<T: LiveArmTask> ArmAgent<T> {
    /// Refuses a decoder whose widths do not fit the arm (z first, then the joint angles).
    pub fn new(name: &str, arm: T::Arm, decoder: DenseMlp) -> Result<Self, String> {
        let n = arm.dof();
        if decoder.output_dim() != n || decoder.input_dim() <= n {
            return Err(format!(
                "agent `{name}`: the decoder takes {} inputs and gives {}; the {n}-joint arm needs z + {n} and {n}",
                decoder.input_dim(),
                decoder.output_dim()
            ));
        }
        Ok(Self { name: name.to_string(), arm, decoder })
    }

    pub fn latent_dim(&self) -> usize {
        self.decoder.input_dim() - self.arm.dof()
    }

    /// One control step of `task`: the decoder's action on (z, q), through the task's motion.
    pub fn step(&self, task: &T, q: &mut [f64], z: &[f64]) {
        let input: Vec<f32> = z.iter().chain(q.iter()).map(|&v| v as f32).collect();
        let action = self.decoder.forward(&input);
        task.step(&self.arm, q, &action);
    }
}

/// What a recording stores of an arm scene after each input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmState {
    pub agent: String,
    pub q: Vec<f64>,
    /// The teacher ghost's joints, when it is shown.
    pub ghost_q: Option<Vec<f64>>,
}

/// The live scene of an arm task.
#[derive(Debug, Clone)]
pub struct ArmLive<T: LiveArmTask> {
    task: T,
    /// The teacher first; starts are drawn for its arm.
    agents: Vec<ArmAgent<T>>,
    active: usize,
    ghost: bool,
    seed: u64,
    resets: u64,
    steps: usize,
    q: Vec<f64>,
    ghost_q: Vec<f64>,
    trace: Vec<T::Point>,
    ghost_trace: Vec<T::Point>,
}

impl<T: LiveArmTask> ArmLive<T> {
    /// A scene of `teacher` and `others` with `first` in control, the teacher's ghost beside it
    /// when `ghost`; starts are seeded with `seed`. Every decoder must take the same z.
    pub fn new(
        task: T,
        teacher: ArmAgent<T>,
        others: Vec<ArmAgent<T>>,
        first: &str,
        ghost: bool,
        seed: u64,
    ) -> Result<Self, String> {
        let mut agents = vec![teacher];
        agents.extend(others);
        let latent = agents[0].latent_dim();
        if let Some(a) = agents.iter().find(|a| a.latent_dim() != latent) {
            return Err(format!("agent `{}` takes a {}-D z, the teacher a {latent}-D one", a.name, a.latent_dim()));
        }
        let active = agent_index(&agents.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), first)?;
        let mut scene = Self {
            task,
            agents,
            active,
            ghost,
            seed,
            resets: 0,
            steps: 0,
            q: Vec::new(),
            ghost_q: Vec::new(),
            trace: Vec::new(),
            ghost_trace: Vec::new(),
        };
        scene.start()?;
        Ok(scene)
    }

    pub fn latent_dim(&self) -> usize {
        self.agents[0].latent_dim()
    }

    /// The task: its region and its control period.
    pub fn region(&self) -> &T {
        &self.task
    }

    pub fn agents(&self) -> Vec<String> {
        self.agents.iter().map(|a| a.name.clone()).collect()
    }

    pub fn agent(&self) -> &str {
        &self.agents[self.active].name
    }

    /// The agent in control and its arm.
    pub fn active(&self) -> &ArmAgent<T> {
        &self.agents[self.active]
    }

    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The joint angles of the arm in control.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The teacher ghost's agent and joints, when shown.
    pub fn ghost(&self) -> Option<(&ArmAgent<T>, &[f64])> {
        self.ghost.then(|| (&self.agents[0], self.ghost_q.as_slice()))
    }

    /// Effector paths since the last start or switch, oldest first: the agent's and the ghost's.
    pub fn traces(&self) -> (&[T::Point], &[T::Point]) {
        (&self.trace, &self.ghost_trace)
    }

    pub fn apply(&mut self, input: &LiveInput) -> Result<(), String> {
        match input {
            LiveInput::Step { z } => {
                let agent = &self.agents[self.active];
                agent.step(&self.task, &mut self.q, z);
                push(&mut self.trace, T::point(&agent.arm, &self.q));
                if self.ghost {
                    let teacher = &self.agents[0];
                    teacher.step(&self.task, &mut self.ghost_q, z);
                    push(&mut self.ghost_trace, T::point(&teacher.arm, &self.ghost_q));
                }
                self.steps += 1;
                Ok(())
            }
            LiveInput::Reset => {
                self.resets += 1;
                self.start()
            }
            LiveInput::Switch { agent } => {
                let names: Vec<&str> = self.agents.iter().map(|a| a.name.as_str()).collect();
                let at = agent_index(&names, agent)?;
                let target = self.active().arm.target(&self.q);
                self.active = at;
                // The new arm and the ghost get as near the effector as their IK goes.
                let q = T::place(&self.active().arm, &target).map_err(|e| self.refused(e))?;
                let ghost_q = T::place(&self.agents[0].arm, &target).map_err(|e| self.refused(e))?;
                self.attach(q, ghost_q);
                Ok(())
            }
        }
    }

    pub fn state(&self) -> ArmState {
        ArmState {
            agent: self.agent().to_string(),
            q: self.q.clone(),
            ghost_q: self.ghost.then(|| self.ghost_q.clone()),
        }
    }

    fn refused(&self, why: String) -> String {
        format!("agent `{}`: {why}", self.agent())
    }

    /// A start of the teacher in the region (its expert's start distribution), the agent in
    /// control on the same effector.
    fn start(&mut self) -> Result<(), String> {
        let mut rng = start_rng(self.seed, self.resets);
        let active = (self.active != 0).then(|| &self.active().arm);
        let (q, ghost_q) = self.task.start(&self.agents[0].arm, active, &mut rng).map_err(|e| self.refused(e))?;
        self.attach(q, ghost_q);
        Ok(())
    }

    /// Puts the agent in control at `q` and the ghost at `ghost_q`; the traces start there.
    fn attach(&mut self, q: Vec<f64>, ghost_q: Vec<f64>) {
        self.trace = vec![T::point(&self.active().arm, &q)];
        self.ghost_trace = vec![T::point(&self.agents[0].arm, &ghost_q)];
        self.q = q;
        self.ghost_q = ghost_q;
    }
}

fn push<P>(trace: &mut Vec<P>, point: P) {
    if trace.len() == TRACE_LEN {
        trace.remove(0);
    }
    trace.push(point);
}

impl<T: LiveArmTask> LiveScene for ArmLive<T> {
    fn task(&self) -> &'static str {
        T::NAME
    }
    fn latent_dim(&self) -> usize {
        ArmLive::latent_dim(self)
    }
    fn dt(&self) -> f64 {
        self.task.dt()
    }
    fn agents(&self) -> Vec<String> {
        ArmLive::agents(self)
    }
    fn agent(&self) -> &str {
        ArmLive::agent(self)
    }
    fn steps(&self) -> usize {
        self.steps
    }
    fn apply_input(&mut self, input: &LiveInput) -> Result<(), String> {
        self.apply(input)
    }
    fn state_text(&self) -> String {
        tagged_state(T::NAME, &self.state())
    }
    fn window(&self) -> Window {
        self.task.window()
    }
    fn picture(&self, _x: [f64; 2], _y: [f64; 2]) -> Picture {
        T::picture(self)
    }
    fn solid(&self) -> Option<Solid> {
        T::solid(self)
    }

    /// The step and its time, z, then the task's own numbers.
    fn numbers(&self, z: &[f64], _games_goal: Option<usize>) -> Vec<String> {
        let codes: Vec<String> = z.iter().map(|v| format!("{v:+.2}")).collect();
        let mut lines = vec![
            format!("step {}  {:.1} s", self.steps, self.steps as f64 * self.task.dt()),
            format!("z {}", codes.join(" ")),
        ];
        lines.extend(T::numbers(self));
        lines
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

#[cfg(test)]
#[path = "live_tests.rs"]
mod tests;
