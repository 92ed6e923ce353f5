//! The PPO expert of the teacher arm: its training ([`training`], resumable, over seeds), its
//! evaluation (Fig. 11, [`evaluation`]) and the datasets cut from its games, balanced over impact
//! heights ([`datasets`]).

pub mod datasets;
pub mod evaluation;
pub mod training;
