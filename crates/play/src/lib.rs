//! `tsl play`: a person steers an arm with z, live in the terminal (ratatui + crossterm) or in a
//! browser ([`web`], with a gamepad, the mouse or the keys), or a script or a recording does,
//! with no terminal at all.
//!
//! - [`play`] runs a session on a [`LiveScene`]: the keyboard, a script ([`session_file::read_script`])
//!   or a replay of a recording drives it; a recording of every input and the state it led to
//!   can be written beside ([`session_file::Recorder`]).
//! - A replay checks each recorded state exactly and stops at the first that differs.
//! - The terminal is restored on every way out: quit, Ctrl-C, an error, a panic.
//!
//! Depends on `tsl-assist` (the live scenes, which know nothing of terminals or pages),
//! `tsl-artifacts`, ratatui, and axum with tokio for the page; the pipeline builds the scene from
//! a run's models, the CLI calls in here.

mod draw;
pub mod film;
pub mod session_file;
mod terminal;
#[cfg(test)]
mod test_scene;
pub mod web;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context as _, Result, anyhow, bail};
use tsl_assist::{LiveInput, LiveScene, RecordedTick, SessionHeader, Tick};

pub use draw::MIN_SIZE;

/// How far z may go, from the keys, the page or a stick.
pub const Z_LIMIT: f64 = 3.0;
use film::Film;
use session_file::{Recorder, Recording, read_script};

/// What drives z.
#[derive(Debug, Clone, PartialEq)]
pub enum Driver {
    /// The arrow keys (or WASD), in the terminal.
    Keyboard,
    /// A script of codes ([`session_file::read_script`]).
    Script(PathBuf),
    /// A recording, every state checked.
    Replay(PathBuf),
    /// A page on 127.0.0.1 at this port (0: any free one), steered by a gamepad, the mouse or the keys.
    Web(u16),
}

impl Driver {
    /// `keyboard`, `script` or `replay`: shown in the UI and saved with a player's games.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Keyboard => "keyboard",
            Self::Script(_) => "script",
            Self::Replay(_) => "replay",
            Self::Web(_) => "web",
        }
    }
}

#[derive(Debug, Clone)]
pub struct PlayOptions {
    pub driver: Driver,
    /// Write the session here (JSON lines).
    pub record: Option<PathBuf>,
    /// No terminal: a script or a replay runs as fast as it can.
    pub headless: bool,
    /// Stop after this many seconds (terminal only).
    pub seconds: Option<f64>,
    /// Scenes that play games: stop once this many games have ended.
    pub games: Option<usize>,
    /// Write the session's film here at its end, for the report to play back ([`film`]).
    pub film: Option<PathBuf>,
}

/// How a session went.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayOutcome {
    /// Control steps taken.
    pub steps: usize,
    /// Frames drawn (0 headless) and the wall time of the session.
    pub frames: usize,
    pub seconds: f64,
    /// Recorded states a replay checked (all equal, or the session fails).
    pub replayed: Option<usize>,
    pub recording: Option<PathBuf>,
}

impl PlayOutcome {
    pub fn frames_per_second(&self) -> f64 {
        if self.seconds > 0.0 { self.frames as f64 / self.seconds } else { 0.0 }
    }
}

/// The scene plus what every input must also do: the recording and the replay's check.
pub(crate) struct Session<'a> {
    pub scene: &'a mut dyn LiveScene,
    recorder: Option<Recorder>,
    /// The film and where it goes, with the code held last.
    film: Option<(Film, PathBuf, Vec<f64>)>,
    games_goal: Option<usize>,
    replayed: usize,
}

impl<'a> Session<'a> {
    fn new(scene: &'a mut dyn LiveScene, header: &SessionHeader, options: &PlayOptions) -> Result<Self> {
        let recorder = options.record.as_deref().map(|p| Recorder::create(p, header)).transpose()?;
        let film = options.film.clone().map(|path| (Film::new(scene), path, vec![0.0; scene.latent_dim()]));
        Ok(Self { scene, recorder, film, games_goal: options.games, replayed: 0 })
    }

    /// Applies `input` and records it with the state it led to.
    pub fn apply(&mut self, input: &LiveInput) -> Result<()> {
        self.scene.apply(input).map_err(|e| anyhow!("{e}"))?;
        if let Some(r) = &mut self.recorder {
            let state = serde_json::value::RawValue::from_string(self.scene.state_text())?;
            r.tick(&Tick { input: input.clone(), state })?;
        }
        if let Some((film, _, held)) = &mut self.film {
            if let LiveInput::Step { z } = input {
                held.clone_from(z);
            }
            film.capture(self.scene, held);
        }
        Ok(())
    }

    /// Applies a recorded tick and checks that the scene reached the recorded state.
    pub fn replay(&mut self, path: &std::path::Path, line: usize, tick: &RecordedTick) -> Result<()> {
        self.apply(&tick.input)?;
        if !tick.matches(&self.scene.state_text()) {
            bail!(
                "{}: line {line}: field `state`: the replay reached {} instead of the recorded {}",
                path.display(),
                self.scene.state_text(),
                tick.state.get()
            );
        }
        self.replayed += 1;
        Ok(())
    }

    /// The games asked for have been played.
    pub fn done(&self) -> bool {
        match (self.games_goal, self.scene.games_ended()) {
            (Some(goal), Some(ended)) => ended >= goal,
            _ => false,
        }
    }

    fn finish(self, frames: usize, start: Instant, replay: bool) -> Result<PlayOutcome> {
        let steps = self.scene.steps();
        let recording = self.recorder.map(Recorder::finish).transpose()?;
        if let Some((film, path, _)) = &self.film {
            tsl_artifacts::write_atomic(path, film.to_json().as_bytes())
                .with_context(|| format!("{}: cannot write the film", path.display()))?;
        }
        Ok(PlayOutcome {
            steps,
            frames,
            seconds: start.elapsed().as_secs_f64(),
            replayed: replay.then_some(self.replayed),
            recording,
        })
    }
}

/// The inputs of a script or a recording, in order, with what a replay checks.
pub(crate) enum Queue {
    Script(std::vec::IntoIter<LiveInput>),
    Replay(Recording, usize),
}

impl Queue {
    fn open(driver: &Driver, scene: &dyn LiveScene, header: &SessionHeader) -> Result<Option<Self>> {
        Ok(match driver {
            Driver::Keyboard | Driver::Web(_) => None,
            Driver::Script(path) => Some(Self::Script(read_script(path, scene.latent_dim())?.into_iter())),
            Driver::Replay(path) => {
                let recording = Recording::read(path)?;
                recording.check(header)?;
                Some(Self::Replay(recording, 0))
            }
        })
    }

    /// Applies the next input and returns it; `None` when there is none left.
    pub fn advance(&mut self, session: &mut Session) -> Result<Option<LiveInput>> {
        match self {
            Self::Script(inputs) => match inputs.next() {
                Some(input) => session.apply(&input).map(|()| Some(input)),
                None => Ok(None),
            },
            Self::Replay(recording, at) => match recording.ticks.get(*at) {
                Some((line, tick)) => {
                    *at += 1;
                    session.replay(&recording.path, *line, tick).map(|()| Some(tick.input.clone()))
                }
                None => Ok(None),
            },
        }
    }
}

/// Runs one session on `scene`; `header` goes at the top of a recording and is checked against a
/// replayed one.
pub fn play(scene: &mut dyn LiveScene, header: &SessionHeader, options: &PlayOptions) -> Result<PlayOutcome> {
    let mut queue = Queue::open(&options.driver, scene, header)?;
    if options.headless && queue.is_none() {
        bail!("--headless needs --script FILE or --replay FILE: the keyboard needs a terminal or a page");
    }
    let start = Instant::now();
    if let Driver::Web(port) = options.driver {
        let mut session = Session::new(scene, header, options)?;
        let frames = web::run(&mut session, options, port)?;
        return session.finish(frames, start, false);
    }
    let replay = matches!(options.driver, Driver::Replay(_));
    if options.headless {
        let mut session = Session::new(scene, header, options)?;
        let queue = queue.as_mut().expect("checked above");
        while !session.done() && queue.advance(&mut session)?.is_some() {}
        return session.finish(0, start, replay);
    }
    terminal::check_size()?;
    let mut session = Session::new(scene, header, options)?;
    let frames = terminal::run(&mut session, queue, options)?;
    session.finish(frames, start, replay)
}
