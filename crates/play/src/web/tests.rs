//! The web session end to end over a real socket, with the toy scene (a point that z moves).

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use tsl_assist::LiveInput;
use tungstenite::{Message as WsMessage, WebSocket, stream::MaybeTlsStream};

use crate::session_file::Recording;
use crate::test_scene::{header, toy};
use crate::{Driver, PlayOptions, play};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

type Socket = WebSocket<MaybeTlsStream<TcpStream>>;

fn connect(port: u16) -> Socket {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        match tungstenite::connect(format!("ws://127.0.0.1:{port}/ws")) {
            Ok((socket, _)) => return socket,
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => panic!("no server on {port}: {e}"),
        }
    }
}

/// Reads messages until one satisfies `until`; returns it.
fn wait_for(socket: &mut Socket, until: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        if let WsMessage::Text(text) = socket.read().unwrap() {
            let value: serde_json::Value = serde_json::from_str(&text).unwrap();
            if until(&value) {
                return value;
            }
        }
    }
    panic!("no such message within 10 s");
}

fn say(socket: &mut Socket, text: &str) {
    socket.send(WsMessage::Text(text.into())).unwrap();
}

fn steps(frame: &serde_json::Value) -> u64 {
    frame["steps"].as_u64().unwrap_or(0)
}

/// A session steered over the socket: the page is served, z moves the point, bad messages are
/// refused on the page and change nothing, a second page is refused, Quit writes the record,
/// and the record replays exactly and matches a script of the same inputs.
#[test]
fn a_web_session_steers_refuses_bad_messages_and_replays_exactly() {
    let port = free_port();
    let dir = std::env::temp_dir().join(format!("tsl-play-web-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let record: PathBuf = dir.join("web.jsonl");
    let options = PlayOptions {
        driver: Driver::Web(port),
        record: Some(record.clone()),
        headless: false,
        seconds: Some(60.0),
        games: None,
        film: None,
    };
    let session = std::thread::spawn(move || play(&mut toy(), &header(), &options).unwrap());
    let mut socket = connect(port);

    let mut page = String::new();
    let mut http = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(http, "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n").unwrap();
    http.read_to_string(&mut page).unwrap();
    assert!(page.starts_with("HTTP/1.1 200") && page.contains("<canvas"), "{page}");

    let first = wait_for(&mut socket, |m| m["type"] == "frame");
    assert_eq!(first["shapes"][0]["kind"], "points");
    say(&mut socket, r#"{"type":"z","z":[1.0,-0.5]}"#);
    let moved = wait_for(&mut socket, |m| m["shapes"][0]["points"][0][0].as_f64().unwrap() > 0.05);
    assert!(moved["shapes"][0]["points"][0][1].as_f64().unwrap() < 0.0);
    for (bad, expected) in [
        ("{", "malformed"),
        (r#"{"type":"z","z":[4.0,0.0]}"#, "outside [-3, 3]"),
        (r#"{"type":"z","z":[1.0]}"#, "field `z`"),
    ] {
        say(&mut socket, bad);
        let frame = wait_for(&mut socket, |m| m["error"].as_str().is_some_and(|e| e.contains(expected)));
        assert_eq!(frame["z"], serde_json::json!([1.0, -0.5]), "a refused z changes nothing");
    }
    socket.send(WsMessage::Binary(vec![1, 2, 3].into())).unwrap();
    wait_for(&mut socket, |m| m["error"].as_str().is_some_and(|e| e.contains("a binary message")));
    let mut second = connect(port);
    let refused = wait_for(&mut second, |m| m["type"] == "refused");
    assert!(refused["message"].as_str().unwrap().contains("another page"));
    say(&mut socket, r#"{"type":"switch"}"#);
    wait_for(&mut socket, |m| m["agent"] == "fast");
    say(&mut socket, r#"{"type":"reset"}"#);
    say(&mut socket, r#"{"type":"z","z":[-0.25,0.75]}"#);
    let at = steps(&wait_for(&mut socket, |m| m["z"] == serde_json::json!([-0.25, 0.75])));
    wait_for(&mut socket, |m| steps(m) >= at + 10);
    say(&mut socket, r#"{"type":"quit"}"#);
    wait_for(&mut socket, |m| m["type"] == "ended");
    let outcome = session.join().unwrap();
    assert!(outcome.steps > 10 && outcome.frames > 0, "{outcome:?}");

    // The record replays exactly, headless.
    let replay = PlayOptions {
        driver: Driver::Replay(record.clone()),
        record: None,
        headless: true,
        seconds: None,
        games: None,
        film: None,
    };
    assert_eq!(play(&mut toy(), &header(), &replay).unwrap().replayed, Some(outcome.steps + 2));
    // A script of the same inputs reaches the same states.
    let recording = Recording::read(&record).unwrap();
    let script: String = recording
        .ticks
        .iter()
        .map(|(_, tick)| match &tick.input {
            LiveInput::Step { z } => format!("1 {} {}\n", z[0], z[1]),
            LiveInput::Reset => "reset\n".into(),
            LiveInput::Switch { agent } => format!("switch {agent}\n"),
        })
        .collect();
    std::fs::write(dir.join("script.txt"), script).unwrap();
    let scripted = dir.join("script.jsonl");
    let by_script = PlayOptions {
        driver: Driver::Script(dir.join("script.txt")),
        record: Some(scripted.clone()),
        headless: true,
        seconds: None,
        games: None,
        film: None,
    };
    play(&mut toy(), &header(), &by_script).unwrap();
    let states = |path: &PathBuf| -> Vec<String> {
        Recording::read(path).unwrap().ticks.iter().map(|(_, t)| t.state.get().to_string()).collect()
    };
    assert_eq!(states(&record), states(&scripted));
    std::fs::remove_dir_all(&dir).ok();
}
