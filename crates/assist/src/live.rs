//! A person steering an arm live, one control step at a time: the model behind `tsl play`.
//!
//! A [`LiveScene`] holds the agents one can switch between, the state of the one in control, and
//! (Circle) a ghost: the teacher driven by the same z from the same effector. It knows nothing of
//! terminals or files: it takes [`LiveInput`]s and shows its [`LiveState`], which is what a
//! recording stores and a replay compares exactly.

use serde::{Deserialize, Serialize};

use crate::live_circle::{CircleLive, CircleState};
use crate::live_tennis::{TennisLive, TennisLiveState};

/// What a person (or a script, or a replay) can do to a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LiveInput {
    /// One control step with code `z`.
    Step {
        #[serde(deserialize_with = "exact_floats")]
        z: Vec<f64>,
    },
    /// A new start (Circle) or a new serve (Tennis); the game in play is abandoned.
    Reset,
    /// Hand control to the agent called `agent`, from where the arm is (Circle) or with a new
    /// serve (Tennis).
    Switch { agent: String },
}

/// The full state of a scene after an input: recorded per step and compared by a replay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LiveState {
    Circle(CircleState),
    Tennis(TennisLiveState),
}

/// What a recording says of the session it holds, checked before a replay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionHeader {
    /// The recording format's version.
    pub tsl_play: u32,
    pub task: String,
    /// The hash of the config the models were trained with.
    pub config_hash: String,
    /// The seed of the starts and serves.
    pub seed: u64,
    /// The agent in control at the start, and the ghost's presence (Circle).
    pub agent: String,
    pub ghost: bool,
}

/// The recording format [`SessionHeader::tsl_play`] this build writes and reads.
pub const SESSION_FORMAT: u32 = 1;

/// One line of a recording after the header: the input and the state it led to.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tick {
    pub input: LiveInput,
    pub state: LiveState,
}

/// A [`Tick`] read back: the state stays the text that was written, because serde_json's float
/// parser (without its `float_roundtrip` feature, which would change how every dataset of the
/// workspace is read) can be one ulp off; the text of two f64 states is equal exactly when their
/// bits are, so a replay compares texts.
#[derive(Debug, Clone, Deserialize)]
pub struct RecordedTick {
    pub input: LiveInput,
    pub state: Box<serde_json::value::RawValue>,
}

impl RecordedTick {
    /// Whether `state` is, bit for bit, the recorded one.
    pub fn matches(&self, state: &LiveState) -> bool {
        serde_json::to_string(state).is_ok_and(|text| text == self.state.get())
    }
}

/// Reads each number of a list from its text with the standard library's exact parser.
fn exact_floats<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
    let raw: Vec<Box<serde_json::value::RawValue>> = Deserialize::deserialize(deserializer)?;
    raw.iter()
        .map(|r| r.get().trim().parse::<f64>().map_err(|e| serde::de::Error::custom(format!("`{}`: {e}", r.get()))))
        .collect()
}

/// Either task's live scene.
#[derive(Debug)]
pub enum LiveScene {
    Circle(CircleLive),
    Tennis(TennisLive),
}

impl LiveScene {
    pub fn task(&self) -> &'static str {
        match self {
            Self::Circle(_) => "circle",
            Self::Tennis(_) => "tennis",
        }
    }

    /// Size of z.
    pub fn latent_dim(&self) -> usize {
        match self {
            Self::Circle(s) => s.latent_dim(),
            Self::Tennis(s) => s.latent_dim(),
        }
    }

    /// The control period (s): Circle's `dt`, Tennis's 20 ms (50 Hz).
    pub fn dt(&self) -> f64 {
        match self {
            Self::Circle(s) => s.dt(),
            Self::Tennis(s) => s.dt(),
        }
    }

    /// The names of the agents one can switch between, in switching order.
    pub fn agents(&self) -> Vec<String> {
        match self {
            Self::Circle(s) => s.agents(),
            Self::Tennis(s) => s.agents(),
        }
    }

    /// The agent in control.
    pub fn agent(&self) -> &str {
        match self {
            Self::Circle(s) => s.agent(),
            Self::Tennis(s) => s.agent(),
        }
    }

    /// The agent after the one in control (wrapping around).
    pub fn next_agent(&self) -> String {
        let names = self.agents();
        let at = names.iter().position(|n| n == self.agent()).unwrap_or(0);
        names[(at + 1) % names.len()].clone()
    }

    /// Control steps taken since the session started.
    pub fn steps(&self) -> usize {
        match self {
            Self::Circle(s) => s.steps(),
            Self::Tennis(s) => s.steps(),
        }
    }

    /// Applies one input; an unknown agent or a code of the wrong size is refused.
    pub fn apply(&mut self, input: &LiveInput) -> Result<(), String> {
        if let LiveInput::Step { z } = input
            && z.len() != self.latent_dim()
        {
            return Err(format!("z has {} entries; this scene's decoders take {}", z.len(), self.latent_dim()));
        }
        match self {
            Self::Circle(s) => s.apply(input),
            Self::Tennis(s) => s.apply(input),
        }
    }

    pub fn state(&self) -> LiveState {
        match self {
            Self::Circle(s) => LiveState::Circle(s.state()),
            Self::Tennis(s) => LiveState::Tennis(s.state()),
        }
    }
}

/// A seeded stream for the `resets`-th start of a session seeded with `seed`.
pub(crate) fn start_rng(seed: u64, resets: u64) -> tsl_rng::Rng {
    tsl_rng::Rng::seed_from(seed).fork(resets)
}

/// The index of agent `name` among `names`, or an error listing them.
pub(crate) fn agent_index(names: &[&str], name: &str) -> Result<usize, String> {
    names
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| format!("unknown agent `{name}` (this scene has {})", names.join(", ")))
}
