//! `tsl play --web`: the session steered from a browser. The simulation runs here, one control
//! step per `dt` of real time as in the terminal; the page (`web/page.html`, served by the
//! binary, nothing fetched from elsewhere) only sends z and draws the frames it is sent, the
//! scene's own [`Picture`](tsl_assist::Picture) as JSON.
//!
//! The server is axum on a small tokio runtime in a thread of its own, bound to 127.0.0.1 only.
//! One page steers at a time: a second is told so and closed. The session steps only while a
//! page is open and not paused; it ends on the page's Quit, on Ctrl-C, at `--seconds` or
//! `--games`, and its record is written as the terminal's.

pub mod messages;

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use axum::extract::State;
use axum::extract::ws::{Message as WsMessage, WebSocket, WebSocketUpgrade};
use axum::response::{Html, IntoResponse};
use axum::routing::get;
use serde::Serialize;
use tokio::sync::{mpsc, watch};
use tsl_assist::{LiveInput, LiveScene, Shape, Solid};

use crate::{PlayOptions, Session};
use messages::{MAX_MESSAGE_BYTES, Message, parse};

const PAGE: &str = include_str!("web/page.html");
/// A frame at least every 20 ms, as the terminal draws.
const FRAME: Duration = Duration::from_millis(20);
/// Messages kept between two control steps; more are dropped and the page is told.
const QUEUE: usize = 256;

/// What the server's tasks and the session share.
struct Shared {
    /// A page is steering.
    connected: AtomicBool,
    /// Ctrl-C, or the session ended: the server stops.
    quit: AtomicBool,
    /// Messages dropped because the queue was full.
    dropped: AtomicUsize,
    /// The page's text messages; a message that is not text arrives as the error said.
    inbox: mpsc::Sender<Result<String, String>>,
    frames: watch::Receiver<String>,
}

/// What the page is sent: the scene's frame, the session's state and the last refusal.
#[derive(Serialize)]
struct Frame<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    title: &'a str,
    keys: &'a str,
    x: [f64; 2],
    y: [f64; 2],
    shapes: &'a [Shape],
    /// The scene in 3-D, for scenes that are (the page draws this instead of `shapes`).
    solid: Option<Solid>,
    numbers: Vec<String>,
    agent: &'a str,
    steps: usize,
    z: &'a [f64],
    paused: bool,
    driver: &'a str,
    error: Option<&'a str>,
    errors: usize,
}

/// Runs the session in the browser until it ends; returns the frames sent.
pub(crate) fn run(session: &mut Session, options: &PlayOptions, port: u16) -> Result<usize> {
    let listener = std::net::TcpListener::bind(("127.0.0.1", port))
        .with_context(|| format!("--port {port}: cannot listen on 127.0.0.1:{port}"))?;
    listener.set_nonblocking(true)?;
    let address = listener.local_addr()?;
    let (inbox, mut inbound) = mpsc::channel(QUEUE);
    let (frames_out, frames) = watch::channel(String::new());
    let shared = Arc::new(Shared {
        connected: AtomicBool::new(false),
        quit: AtomicBool::new(false),
        dropped: AtomicUsize::new(0),
        inbox,
        frames,
    });
    let server = spawn_server(listener, shared.clone())?;
    eprintln!("tsl play --web: open http://{address}/ in a browser; the page's Quit or Ctrl-C here ends the session");
    let result = steer(session, options, &shared, &mut inbound, &frames_out);
    // The open page sees its frames end, says so and closes; then the server stops.
    drop(frames_out);
    shared.quit.store(true, Ordering::SeqCst);
    server.join().map_err(|_| anyhow::anyhow!("the web server's thread panicked"))??;
    result
}

/// The loop of the session: messages in, a control step per `dt`, a frame out.
fn steer(
    session: &mut Session,
    options: &PlayOptions,
    shared: &Shared,
    inbound: &mut mpsc::Receiver<Result<String, String>>,
    frames_out: &watch::Sender<String>,
) -> Result<usize> {
    let dt = Duration::from_secs_f64(session.scene.dt());
    let latent_dim = session.scene.latent_dim();
    let mut z = vec![0.0; latent_dim];
    let (mut paused, mut aspect, mut pending) = (false, 1.6, VecDeque::new());
    let (mut error, mut errors, mut frames) = (None::<String>, 0usize, 0usize);
    let start = Instant::now();
    let mut next_step = start;
    while !shared.quit.load(Ordering::SeqCst) && !session.done() {
        if options.seconds.is_some_and(|limit| start.elapsed().as_secs_f64() >= limit) {
            break;
        }
        let mut quit = false;
        while let Ok(received) = inbound.try_recv() {
            match received.and_then(|text| parse(&text, latent_dim)) {
                Ok(Message::Z { z: code }) => z = code,
                Ok(Message::Reset) => pending.push_back(LiveInput::Reset),
                Ok(Message::Switch) => pending.push_back(LiveInput::Switch { agent: session.scene.next_agent() }),
                Ok(Message::Pause) => paused = !paused,
                Ok(Message::Aspect { ratio }) => aspect = ratio,
                Ok(Message::Quit) => quit = true,
                Err(e) => {
                    eprintln!("tsl play --web: refused a message: {e}");
                    (error, errors) = (Some(e), errors + 1);
                }
            }
        }
        let dropped = shared.dropped.swap(0, Ordering::SeqCst);
        if dropped > 0 {
            let e = format!("{dropped} messages dropped: more than {QUEUE} arrived between two control steps");
            eprintln!("tsl play --web: {e}");
            (error, errors) = (Some(e), errors + dropped);
        }
        if quit {
            break;
        }
        let now = Instant::now();
        let steering = shared.connected.load(Ordering::SeqCst) && !paused;
        if !steering {
            next_step = now;
        }
        while steering && now >= next_step {
            match pending.pop_front() {
                Some(input) => session.apply(&input)?,
                None => session.apply(&LiveInput::Step { z: z.clone() })?,
            }
            next_step += dt;
            if now.saturating_duration_since(next_step) > 5 * dt {
                next_step = now;
            }
        }
        // Frames are built only for an open page.
        if shared.connected.load(Ordering::SeqCst) {
            let frame = frame_json(session, options, (&z, paused, aspect), (error.as_deref(), errors))?;
            frames_out.send_replace(frame);
            frames += 1;
        }
        // Sleep to the next step or frame, whichever comes first (a frame every 20 ms at most).
        let now = Instant::now();
        let wake = if steering { next_step.min(now + FRAME) } else { now + FRAME };
        std::thread::sleep(wake.saturating_duration_since(now));
    }
    Ok(frames)
}

/// The frame of the scene as it is now, in a world window of the canvas's aspect.
fn frame_json(
    session: &Session,
    options: &PlayOptions,
    (z, paused, aspect): (&[f64], bool, f64),
    (error, errors): (Option<&str>, usize),
) -> Result<String> {
    let scene: &dyn LiveScene = session.scene;
    let (x, y) = scene.window().bounds(aspect);
    let picture = scene.picture(x, y);
    let frame = Frame {
        kind: "frame",
        title: &picture.title,
        keys: picture.keys,
        x,
        y,
        shapes: &picture.shapes,
        solid: scene.solid(),
        numbers: scene.numbers(z, options.games),
        agent: scene.agent(),
        steps: scene.steps(),
        z,
        paused,
        driver: options.driver.name(),
        error,
        errors,
    };
    Ok(serde_json::to_string(&frame)?)
}

/// The server's thread: the page at `/`, its WebSocket at `/ws`, until `quit`.
fn spawn_server(listener: std::net::TcpListener, shared: Arc<Shared>) -> Result<std::thread::JoinHandle<Result<()>>> {
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    // The page with the scene's drawing code, which report.html's replays share.
    let page_text: Arc<str> = PAGE.replace("/*tsl-scene.js*/", tsl_report::SCENE_JS).into();
    Ok(std::thread::spawn(move || {
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::from_std(listener)?;
            let app = axum::Router::new()
                .route("/", get(move || std::future::ready(Html(page_text.to_string()))))
                .route("/ws", get(socket))
                .with_state(shared.clone());
            let stop = shared.clone();
            let shutdown = async move {
                tokio::select! {
                    _ = tokio::signal::ctrl_c() => eprintln!("tsl play --web: Ctrl-C: ending the session"),
                    _ = terminated() => eprintln!("tsl play --web: terminated: ending the session"),
                    _ = ended(&stop) => {}
                }
                stop.quit.store(true, Ordering::SeqCst);
            };
            axum::serve(listener, app).with_graceful_shutdown(shutdown).await?;
            Ok(())
        })
    }))
}

/// The session ended (its loop set `quit`).
async fn ended(shared: &Shared) {
    while !shared.quit.load(Ordering::SeqCst) {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A SIGTERM (a `kill`), which ends the session as Ctrl-C does, its record written.
async fn terminated() {
    #[cfg(unix)]
    if let Ok(mut signal) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
        signal.recv().await;
        return;
    }
    std::future::pending::<()>().await
}

async fn socket(upgrade: WebSocketUpgrade, State(shared): State<Arc<Shared>>) -> impl IntoResponse {
    upgrade.max_message_size(MAX_MESSAGE_BYTES * 2).on_upgrade(move |ws| page(ws, shared))
}

/// One page: its messages into the session's queue, the latest frame out at each change.
async fn page(mut ws: WebSocket, shared: Arc<Shared>) {
    if shared.connected.swap(true, Ordering::SeqCst) {
        let refusal = r#"{"type":"refused","message":"another page is steering this session: close it, then reload"}"#;
        let _ = ws.send(WsMessage::Text(refusal.into())).await;
        let _ = ws.send(WsMessage::Close(None)).await;
        return;
    }
    let mut frames = shared.frames.clone();
    loop {
        tokio::select! {
            incoming = ws.recv() => match incoming {
                Some(Ok(WsMessage::Text(text))) => {
                    if shared.inbox.try_send(Ok(text.to_string())).is_err() {
                        shared.dropped.fetch_add(1, Ordering::SeqCst);
                    }
                }
                Some(Ok(WsMessage::Binary(_))) => {
                    let refusal = "a binary message: the page sends its messages as JSON text".to_string();
                    if shared.inbox.try_send(Err(refusal)).is_err() {
                        shared.dropped.fetch_add(1, Ordering::SeqCst);
                    }
                }
                Some(Ok(_)) => {}
                Some(Err(_)) | None => break,
            },
            changed = frames.changed() => {
                if changed.is_err() || shared.quit.load(Ordering::SeqCst) {
                    let _ = ws.send(WsMessage::Text(r#"{"type":"ended"}"#.into())).await;
                    break;
                }
                let frame = frames.borrow_and_update().clone();
                if ws.send(WsMessage::Text(frame.into())).await.is_err() {
                    break;
                }
            }
        }
        if shared.quit.load(Ordering::SeqCst) {
            let _ = ws.send(WsMessage::Text(r#"{"type":"ended"}"#.into())).await;
            break;
        }
    }
    shared.connected.store(false, Ordering::SeqCst);
}

#[cfg(test)]
mod tests;
