//! The terminal loop: keys in, one control step per `dt` of real time, a frame every 20 ms.

use std::collections::VecDeque;
use std::io::IsTerminal;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use tsl_assist::{LiveInput, LiveScene};

use crate::draw::{self, MIN_SIZE, View};
use crate::{PlayOptions, Queue, Session, Z_LIMIT};

/// A frame every 20 ms: 50 frames per second when drawing keeps up.
const FRAME: Duration = Duration::from_millis(20);
/// How far one key press moves z.
const Z_STEP: f64 = 0.1;

/// Refuses to start without a terminal of at least [`MIN_SIZE`].
pub fn check_size() -> Result<()> {
    if !std::io::stdout().is_terminal() {
        bail!(
            "`tsl play` draws in a terminal, and standard output is not one (use --script FILE or --replay FILE --headless)"
        );
    }
    let (w, h) = ratatui::crossterm::terminal::size().context("reading the terminal's size")?;
    if w < MIN_SIZE.0 || h < MIN_SIZE.1 {
        bail!("the terminal is {w}x{h}; `tsl play` needs at least {}x{}", MIN_SIZE.0, MIN_SIZE.1);
    }
    Ok(())
}

/// Puts the terminal back when dropped: on return, on `?` and while a panic unwinds (ratatui's
/// own panic hook restores it too when the panic aborts instead).
struct Restore;

impl Drop for Restore {
    fn drop(&mut self) {
        ratatui::restore();
    }
}

/// What the keys have done to the session.
struct Keys {
    z: Vec<f64>,
    paused: bool,
    quit: bool,
    pending: VecDeque<LiveInput>,
}

impl Keys {
    fn handle(&mut self, key: KeyEvent, scene: &dyn LiveScene, keyboard: bool) {
        if key.kind == KeyEventKind::Release {
            return;
        }
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        match key.code {
            KeyCode::Char('c') if ctrl => self.quit = true,
            KeyCode::Char('q') | KeyCode::Esc => self.quit = true,
            KeyCode::Char(' ') | KeyCode::Char('p') => self.paused = !self.paused,
            _ if !keyboard => {}
            KeyCode::Char('r') => self.pending.push_back(LiveInput::Reset),
            KeyCode::Tab | KeyCode::Char('n') => {
                self.pending.push_back(LiveInput::Switch { agent: scene.next_agent() })
            }
            KeyCode::Char('0') | KeyCode::Char('c') => self.z.iter_mut().for_each(|v| *v = 0.0),
            code => {
                // A 2-D z: left/right move z[0], up/down z[1]; a 1-D z: up/down.
                let two = self.z.len() == 2;
                let (axis, sign) = match code {
                    KeyCode::Up | KeyCode::Char('w') => (usize::from(two), 1.0),
                    KeyCode::Down | KeyCode::Char('s') => (usize::from(two), -1.0),
                    KeyCode::Right | KeyCode::Char('d') if two => (0, 1.0),
                    KeyCode::Left | KeyCode::Char('a') if two => (0, -1.0),
                    _ => return,
                };
                let v = &mut self.z[axis];
                // Rounded to the step so that repeated presses land on clean values.
                *v = ((*v + sign * Z_STEP) / Z_STEP).round() * Z_STEP;
                *v = v.clamp(-Z_LIMIT, Z_LIMIT);
            }
        }
    }
}

/// Runs the session in the terminal until quit, the end of a script or recording, `--seconds`
/// or `--games`; returns the frames drawn.
pub fn run(session: &mut Session, mut queue: Option<Queue>, options: &PlayOptions) -> Result<usize> {
    let mut terminal = ratatui::try_init().context("setting up the terminal")?;
    let _restore = Restore;
    let dt = Duration::from_secs_f64(session.scene.dt());
    let keyboard = queue.is_none();
    let driver = options.driver.name();
    let mut keys =
        Keys { z: vec![0.0; session.scene.latent_dim()], paused: false, quit: false, pending: VecDeque::new() };
    let start = Instant::now();
    let (mut next_frame, mut next_step) = (start, start);
    let (mut frames, mut window, mut window_start, mut fps) = (0usize, 0usize, start, 0.0);
    let mut finished = false;
    while !keys.quit && !finished && !session.done() {
        if let Some(limit) = options.seconds
            && start.elapsed().as_secs_f64() >= limit
        {
            break;
        }
        while event::poll(next_frame.saturating_duration_since(Instant::now()))? {
            if let Event::Key(key) = event::read()? {
                keys.handle(key, session.scene, keyboard);
            }
        }
        let now = Instant::now();
        if keys.paused {
            next_step = now;
        }
        while !keys.paused && now >= next_step && !finished {
            match &mut queue {
                None => match keys.pending.pop_front() {
                    Some(input) => session.apply(&input)?,
                    None => session.apply(&LiveInput::Step { z: keys.z.clone() })?,
                },
                Some(q) => match q.advance(session)? {
                    // The z panel shows the code the script or recording gave.
                    Some(LiveInput::Step { z }) => keys.z = z,
                    Some(_) => {}
                    None => finished = true,
                },
            }
            next_step += dt;
            // After a stall (a slow frame, a suspended terminal) the game goes on from now
            // instead of racing to catch up.
            if now.saturating_duration_since(next_step) > 5 * dt {
                next_step = now;
            }
        }
        let view = View { z: &keys.z, paused: keys.paused, fps, driver, games_goal: options.games };
        terminal.draw(|f| draw::frame(f, session.scene, &view)).context("drawing a frame")?;
        frames += 1;
        window += 1;
        let since = window_start.elapsed().as_secs_f64();
        if since >= 1.0 {
            fps = window as f64 / since;
            (window, window_start) = (0, Instant::now());
        }
        next_frame += FRAME;
        if next_frame < Instant::now() {
            next_frame = Instant::now();
        }
    }
    Ok(frames)
}
