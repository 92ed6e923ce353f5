//! The interface every reinforcement-learning environment here offers: N games stepped together.

/// A batch of `num_envs` independent games of one environment, stepped together.
///
/// Buffers are row-major: observations `[num_envs, obs_dim]`, actions `[num_envs, action_dim]`
/// with every action in [-1, 1]. A game that ends is reset at once inside `step`: its row of
/// `obs` then holds the first observation of the new game, and its row of `final_obs` the last
/// observation of the game that ended (what a value function bootstraps from at a time limit).
pub trait VecEnv {
    fn num_envs(&self) -> usize;
    fn obs_dim(&self) -> usize;
    fn action_dim(&self) -> usize;
    /// Starts every game afresh; the same seed gives the same games.
    fn reset(&mut self, seed: u64, obs: &mut [f32]);
    /// Advances every game by one control step.
    fn step(&mut self, actions: &[f32], out: &mut StepOutput);
}

/// What one step of a [`VecEnv`] writes, one entry (or row) per game.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutput {
    pub obs: Vec<f32>,
    pub final_obs: Vec<f32>,
    pub rewards: Vec<f32>,
    /// The game ended by the task's own rule (the ball fell, the pendulum never does).
    pub terminated: Vec<bool>,
    /// The game was cut by the time limit.
    pub truncated: Vec<bool>,
}

impl StepOutput {
    pub fn new(num_envs: usize, obs_dim: usize) -> Self {
        Self {
            obs: vec![0.0; num_envs * obs_dim],
            final_obs: vec![0.0; num_envs * obs_dim],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
        }
    }
}
