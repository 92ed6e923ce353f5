//! A person steering an arm live, one control step at a time: the model behind `tsl play`.
//!
//! A [`LiveScene`] holds the agents one can switch between and the state of the one in control.
//! It knows nothing of terminals or files: it takes [`LiveInput`]s, shows its state as text, which
//! is what a recording stores and a replay compares exactly, and describes itself as a
//! [`Picture`] that the terminal draws.

use serde::{Deserialize, Serialize};

use crate::picture::{Picture, Solid, Window};

/// What a person (or a script, or a replay) can do to a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LiveInput {
    /// One control step with code `z`.
    Step {
        #[serde(deserialize_with = "exact_floats")]
        z: Vec<f64>,
    },
    /// A new start (a new game, where the scene plays games; the game in play is abandoned).
    Reset,
    /// Hand control to the agent called `agent` (from where the arm is, or with a new game, as
    /// the scene does it).
    Switch { agent: String },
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
    /// The agent in control at the start, and whether a ghost (the teacher beside it) is drawn.
    pub agent: String,
    pub ghost: bool,
}

/// The recording format [`SessionHeader::tsl_play`] this build writes and reads.
pub const SESSION_FORMAT: u32 = 1;

/// One line of a recording after the header: the input and the state it led to.
#[derive(Debug, Clone, Serialize)]
pub struct Tick {
    pub input: LiveInput,
    pub state: Box<serde_json::value::RawValue>,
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
    /// Whether `state` (a scene's [`LiveScene::state_text`]) is, bit for bit, the recorded one.
    pub fn matches(&self, state: &str) -> bool {
        state == self.state.get()
    }
}

/// Reads each number of a list from its text with the standard library's exact parser.
fn exact_floats<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
    let raw: Vec<Box<serde_json::value::RawValue>> = Deserialize::deserialize(deserializer)?;
    raw.iter()
        .map(|r| r.get().trim().parse::<f64>().map_err(|e| serde::de::Error::custom(format!("`{}`: {e}", r.get()))))
        .collect()
}

/// A scene a person steers live: the agents one can switch between and the state of the one in
/// control. Each task implements it; the terminal of `tsl play` draws its [`Picture`] and records
/// its state.
pub trait LiveScene: std::any::Any {
    /// The config's `task` value.
    fn task(&self) -> &'static str;
    /// Size of z.
    fn latent_dim(&self) -> usize;
    /// The control period (s).
    fn dt(&self) -> f64;
    /// The names of the agents one can switch between, in switching order.
    fn agents(&self) -> Vec<String>;
    /// The agent in control.
    fn agent(&self) -> &str;
    /// Control steps taken since the session started.
    fn steps(&self) -> usize;
    /// Applies one input whose code has the scene's size; an unknown agent is refused.
    fn apply_input(&mut self, input: &LiveInput) -> Result<(), String>;
    /// The full state as recorded: the JSON text `{"TASK": STATE}` ([`tagged_state`]).
    fn state_text(&self) -> String;
    /// Which part of the world the scene is seen through.
    fn window(&self) -> Window;
    /// What the scene looks like now, in the world window `x` by `y` (the terminal's [`Window`]
    /// once fitted to its cells).
    fn picture(&self, x: [f64; 2], y: [f64; 2]) -> Picture;
    /// The scene in 3-D, for scenes that are 3-D (the web page draws it with a camera one can
    /// turn; the terminal draws [`picture`](Self::picture)).
    fn solid(&self) -> Option<Solid> {
        None
    }
    /// The panel's numbers; `games_goal` is the games asked for (`--games`).
    fn numbers(&self, z: &[f64], games_goal: Option<usize>) -> Vec<String>;
    /// The games that ended, for scenes that play games (a session stops at `--games`).
    fn games_ended(&self) -> Option<usize> {
        None
    }
    /// A line said when the session ends (the games played), if the scene has one.
    fn closing_line(&self) -> Option<String> {
        None
    }
    /// The scene itself, for the task that made it (saving its games).
    fn as_any(&self) -> &dyn std::any::Any;
}

impl dyn LiveScene {
    /// The agent after the one in control (wrapping around).
    pub fn next_agent(&self) -> String {
        let names = self.agents();
        let at = names.iter().position(|n| n == self.agent()).unwrap_or(0);
        names[(at + 1) % names.len()].clone()
    }

    /// Applies one input; an unknown agent or a code of the wrong size is refused.
    pub fn apply(&mut self, input: &LiveInput) -> Result<(), String> {
        if let LiveInput::Step { z } = input
            && z.len() != self.latent_dim()
        {
            return Err(format!("z has {} entries; this scene's decoders take {}", z.len(), self.latent_dim()));
        }
        self.apply_input(input)
    }

    /// Applies `inputs` in order and gives the state text after each, as a recording holds them.
    pub fn states_after(&mut self, inputs: &[LiveInput]) -> Result<Vec<String>, String> {
        inputs.iter().map(|input| self.apply(input).map(|()| self.state_text())).collect()
    }
}

impl std::fmt::Debug for dyn LiveScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} scene ({} in control)", self.task(), self.agent())
    }
}

/// A scene's state as a recording holds it: `{"TASK": STATE}`, the text compared by a replay.
pub fn tagged_state<S: Serialize>(task: &str, state: &S) -> String {
    let key = serde_json::to_string(task).expect("a task name serialises");
    format!("{{{key}:{}}}", serde_json::to_string(state).expect("a live state serialises"))
}

/// A seeded stream for the `resets`-th start of a session seeded with `seed`.
pub fn start_rng(seed: u64, resets: u64) -> tsl_rng::Rng {
    tsl_rng::Rng::seed_from(seed).fork(resets)
}

/// The index of agent `name` among `names`, or an error listing them.
pub fn agent_index(names: &[&str], name: &str) -> Result<usize, String> {
    names
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| format!("unknown agent `{name}` (this scene has {})", names.join(", ")))
}
