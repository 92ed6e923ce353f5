//! `tsl play --web` in a real browser: Debian's Chromium, headless, driven over WebDriver by its
//! chromedriver (`fantoccini`). For each task's small run the page loads and draws with no page
//! error, and a screenshot is kept in `target/web-screenshots/TASK.png`. A gamepad stub
//! (`navigator.getGamepads`, put in before the page's own script) steers. On Circle the stick's z
//! reaches the states a script of the same z reaches, and a second page is refused. On Tabletop
//! the scene is drawn in 3-D, a mouse drag turns the camera, and Ctrl-C ends the session with a
//! record that replays exactly. On Tennis a player's web games count in `tsl eval` and Fig. 13.
//! Each session's film then plays in the task's report.html, which opens with it, and no
//! report table runs off a 1280-pixel window.
//! CI installs `chromium` and `chromium-driver` (`.ci/run`); `CHROMIUM` and `CHROMEDRIVER` name
//! other binaries.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{read_json, root, scratch, stderr, tsl};
use fantoccini::actions::{InputSource, MOUSE_BUTTON_LEFT, MouseActions, PointerAction};
use fantoccini::wd::WebDriverCompatibleCommand;
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};

/// Records the page's errors and console errors, and stubs a gamepad whose left stick is held
/// at `window.stickY` (no gamepad until a test sets it).
const HOOKS: &str = r#"
window.pageErrors = [];
window.addEventListener('error', (e) => window.pageErrors.push(String(e.message)));
const consoleError = console.error;
console.error = (...a) => { window.pageErrors.push(a.join(' ')); consoleError(...a); };
Object.defineProperty(navigator, 'getGamepads', { value: () =>
  window.stickY === undefined ? [] : [{ axes: [0, window.stickY], buttons: [] }] });
"#;

/// A DevTools command passed through chromedriver (`goog/cdp/execute`).
#[derive(Debug)]
struct Cdp {
    command: &'static str,
    params: Value,
}

impl WebDriverCompatibleCommand for Cdp {
    fn endpoint(&self, base: &url::Url, session: Option<&str>) -> Result<url::Url, url::ParseError> {
        base.join(&format!("session/{}/goog/cdp/execute", session.unwrap_or_default()))
    }
    fn method_and_body(&self, _url: &url::Url) -> (http::Method, Option<String>) {
        (http::Method::POST, Some(json!({ "cmd": self.command, "params": self.params }).to_string()))
    }
}

/// A headless Chromium under its chromedriver, and a runtime to drive it from a plain test.
struct Browser {
    driver: Child,
    client: Option<Client>,
    runtime: tokio::runtime::Runtime,
}

impl Browser {
    fn start() -> Self {
        let chromedriver = std::env::var("CHROMEDRIVER").unwrap_or_else(|_| "chromedriver".into());
        let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
        let port = free_port();
        let driver = Command::new(&chromedriver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("{chromedriver}: {e} (install chromium and chromium-driver, as .ci/run does)"));
        let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        let profile = std::env::temp_dir().join(format!("tsl-chromium-{}-{port}", std::process::id()));
        let capabilities = json!({ "goog:chromeOptions": { "binary": chromium, "args": [
            "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
            "--disable-background-networking", "--window-size=1280,800",
            format!("--user-data-dir={}", profile.display()),
        ] } });
        let capabilities = capabilities.as_object().unwrap().clone();
        let url = format!("http://127.0.0.1:{port}/");
        let deadline = Instant::now() + Duration::from_secs(30);
        let client = loop {
            let connector = hyper_util::client::legacy::connect::HttpConnector::new();
            match runtime.block_on(ClientBuilder::new(connector).capabilities(capabilities.clone()).connect(&url)) {
                Ok(client) => break client,
                Err(e) if Instant::now() > deadline => panic!("chromedriver on {port} gave no browser: {e}"),
                Err(_) => std::thread::sleep(Duration::from_millis(100)),
            }
        };
        Self { driver, client: Some(client), runtime }
    }

    fn client(&self) -> &Client {
        self.client.as_ref().unwrap()
    }

    /// The value of a JavaScript expression in the page.
    fn eval(&self, expression: &str) -> Value {
        self.runtime.block_on(self.client().execute(&format!("return ({expression});"), vec![])).unwrap()
    }

    fn text(&self, id: &str) -> String {
        self.eval(&format!("document.getElementById('{id}').textContent")).as_str().unwrap().to_string()
    }

    /// Waits (up to 60 s) until `expression` is true in the page.
    fn wait_until(&self, expression: &str) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while self.eval(expression) != json!(true) {
            assert!(
                Instant::now() < deadline,
                "`{expression}` stayed false; page errors: {}",
                self.eval("window.pageErrors")
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Opens the session's page with the hooks in, waits for its frames, checks that it drew and
    /// had no error, and keeps a screenshot as `target/web-screenshots/NAME.png`.
    fn open(&self, port: u16, name: &str) {
        let hooks = Cdp { command: "Page.addScriptToEvaluateOnNewDocument", params: json!({ "source": HOOKS }) };
        self.runtime.block_on(self.client().issue_cmd(hooks)).unwrap();
        self.runtime.block_on(self.client().goto(&format!("http://127.0.0.1:{port}/"))).unwrap();
        self.wait_until("Number(document.getElementById('steps').textContent) > 5");
        assert_eq!(self.eval("window.pageErrors"), json!([]), "{name}: the page had errors");
        // The canvas holds the scene: many of its pixels are not the background.
        let lit = "(() => { const c = document.getElementById('scene'); \
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; let n = 0; \
            for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] > 0) n++; return n; })()";
        let pixels = self.eval(lit).as_u64().unwrap();
        assert!(pixels > 2000, "{name}: the canvas is nearly blank ({pixels} lit pixels)");
        self.screenshot(name);
    }

    fn screenshot(&self, name: &str) {
        let png = self.runtime.block_on(self.client().screenshot()).unwrap();
        let dir = root().join("target/web-screenshots");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(format!("{name}.png")), png).unwrap();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if let Some(client) = self.client.take() {
            let _ = self.runtime.block_on(client.close());
        }
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

/// `tsl eval` on the run, then its report.html in the browser: the page opens with the recorded
/// session's replay, which plays; every table fits the 1280-pixel window. A screenshot is kept
/// as `NAME-report.png`.
fn report_replays(browser: &Browser, config: &str, out: &str, name: &str) {
    let o = tsl(&["eval", "--config", config, "--out", out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = std::fs::canonicalize(PathBuf::from(out).join("report.html")).unwrap();
    browser.runtime.block_on(browser.client().goto(&format!("file://{}", report.display()))).unwrap();
    browser.wait_until("document.querySelector('figure.replay') !== null && document.querySelector('figure.replay').replay !== undefined");
    assert_eq!(
        browser.eval("document.querySelector('h1').nextElementSibling.className"),
        json!("replay"),
        "{name}: the report opens with the replay"
    );
    let frames = browser.eval("document.querySelector('figure.replay').replay.frames").as_u64().unwrap();
    assert!(frames > 10, "{name}: {frames} frames");
    browser.eval("document.querySelector('figure.replay button').click()");
    browser.wait_until("document.querySelector('figure.replay').replay.index() > 5");
    let lit = "(() => { const c = document.querySelector('figure.replay canvas'); \
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; let n = 0; \
        for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] > 0) n++; return n; })()";
    let pixels = browser.eval(lit).as_u64().unwrap();
    assert!(pixels > 2000, "{name}: the replay is nearly blank ({pixels} lit pixels)");
    let overflowing = "[...document.querySelectorAll('table')].filter((t) => t.scrollWidth > t.clientWidth + 1 || \
        t.getBoundingClientRect().right > window.innerWidth).length";
    assert_eq!(browser.eval(overflowing), json!(0), "{name}: a table runs off the page");
    browser.screenshot(&format!("{name}-report"));
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A task's small run, trained in `dir`: its config and its folder.
fn small_run(dir: &Path, task: &str) -> (String, String) {
    let config = root().join(format!("configs/{task}-small.toml")).to_string_lossy().into_owned();
    let out = dir.join(task).to_string_lossy().into_owned();
    let o = tsl(&["run", "--config", &config, "--out", &out]);
    assert!(o.status.success(), "{task}: {}", stderr(&o));
    (config, out)
}

/// `tsl play ARGS --web --port P` in the background, once its page answers.
fn serve(args: &[&str], port: u16) -> Child {
    let port_text = port.to_string();
    let child = Command::new(env!("CARGO_BIN_EXE_tsl"))
        .args(args)
        .args(["--web", "--port", &port_text])
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < deadline, "the page on port {port} did not open");
        std::thread::sleep(Duration::from_millis(50));
    }
    child
}

/// Waits (up to 120 s) for the session to end by itself; its log.
fn ended(mut server: Child) -> String {
    let deadline = Instant::now() + Duration::from_secs(120);
    while server.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "the session did not end");
        std::thread::sleep(Duration::from_millis(50));
    }
    let output = server.wait_with_output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The states of a recording, after its header.
fn states(path: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| serde_json::from_str::<Value>(l).unwrap()["state"].clone()).collect()
}

/// `tsl play ARGS --replay RECORD --headless` says the record reproduced exactly.
fn replays_exactly(args: &[&str], record: &Path) {
    let record = record.to_string_lossy();
    let o = tsl(&[args, &["--replay", &record, "--headless"]].concat());
    assert!(o.status.success() && stderr(&o).contains("reproduced exactly"), "{}", stderr(&o));
}

/// `tsl play`'s arguments for `agent` on a run, the teacher's ghost beside it.
fn play_args<'a>(config: &'a str, out: &'a str, agent: &'a str) -> [&'a str; 9] {
    ["play", "--config", config, "--out", out, "--agent", agent, "--ghost", "teacher"]
}

/// A small run of a task, and a web session on it (`play_args`, recording to `web.jsonl`, for at
/// most 120 s) whose page is open in a browser.
struct WebSession {
    dir: PathBuf,
    config: String,
    out: String,
    record: PathBuf,
    port: u16,
    server: Child,
    browser: Browser,
}

impl WebSession {
    fn start(task: &str, agent: &str) -> Self {
        let dir = scratch(&format!("web-{task}"));
        let (config, out) = small_run(&dir, task);
        let record = dir.join("web.jsonl");
        let record_text = record.to_string_lossy().into_owned();
        let port = free_port();
        let base = play_args(&config, &out, agent);
        let server = serve(&[&base[..], &["--record", &record_text, "--seconds", "120"]].concat(), port);
        let browser = Browser::start();
        browser.open(port, task);
        WebSession { dir, config, out, record, port, server, browser }
    }
}

#[test]
fn circle_page_is_steered_by_a_gamepad_as_a_script_steers_and_refuses_a_second_page() {
    let WebSession { dir, config, out, record, port, server, browser } = WebSession::start("circle", "4r");
    let base = play_args(&config, &out, "4r");
    browser.eval("window.stickY = -0.5");
    browser.wait_until("document.getElementById('source').textContent === 'gamepad'");
    browser.wait_until("document.getElementById('z').textContent === '0.00, 1.50'");
    let at: usize = browser.text("steps").parse().unwrap();
    browser.wait_until(&format!("Number(document.getElementById('steps').textContent) > {}", at + 20));
    // The pad draws z's history: the held code is in it.
    browser.wait_until("window.zHistory.filter((z) => z[0] === 0 && z[1] === 1.5).length > 10");

    // A second page is told, in one line, and steers nothing.
    let client = browser.client();
    let first = browser.runtime.block_on(client.window()).unwrap();
    let second = browser.runtime.block_on(client.new_window(true)).unwrap();
    browser.runtime.block_on(client.switch_to_window(second.handle)).unwrap();
    browser.runtime.block_on(client.goto(&format!("http://127.0.0.1:{port}/"))).unwrap();
    browser.wait_until("document.getElementById('error').textContent.includes('another page is steering')");
    browser.runtime.block_on(client.close_window()).unwrap();
    browser.runtime.block_on(client.switch_to_window(first)).unwrap();

    browser.runtime.block_on(async { client.find(Locator::Id("quit")).await?.click().await }).unwrap();
    ended(server);

    // The record replays exactly, and a script of its inputs reaches the same states.
    replays_exactly(&base, &record);
    let lines: Vec<Value> =
        std::fs::read_to_string(&record).unwrap().lines().skip(1).map(|l| serde_json::from_str(l).unwrap()).collect();
    let held: Vec<&Value> = lines.iter().map(|l| &l["input"]["step"]["z"]).collect();
    assert!(held.iter().filter(|z| **z == &json!([0.0, 1.5])).count() > 20, "the stick's z was played");
    let script: String = held.iter().map(|z| format!("1 {} {}\n", z[0], z[1])).collect();
    let script_path = dir.join("same.txt");
    std::fs::write(&script_path, script).unwrap();
    let scripted = dir.join("scripted.jsonl");
    let (script_text, scripted_text) = (script_path.to_string_lossy(), scripted.to_string_lossy());
    let o = tsl(&[&base[..], &["--script", &script_text, "--headless", "--record", &scripted_text]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(states(&record), states(&scripted));
    report_replays(&browser, &config, &out, "circle");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tabletop_page_draws_the_arms_in_3d_a_drag_turns_the_camera_and_ctrl_c_keeps_the_record() {
    let WebSession { dir, config, out, record, server, browser, .. } = WebSession::start("tabletop", "ur5e");
    let base = play_args(&config, &out, "ur5e");
    assert_eq!(browser.text("view"), "View: 3-D (v)", "the tabletop scene is drawn in 3-D");
    assert_eq!(browser.eval("document.getElementById('view').hidden"), json!(false));
    browser.eval("window.stickY = 0.4");
    browser.wait_until("document.getElementById('source').textContent === 'gamepad'");

    let yaw = browser.eval("camera.yaw").as_f64().unwrap();
    browser
        .runtime
        .block_on(async {
            let canvas = browser.client().find(Locator::Id("scene")).await?;
            let drag = MouseActions::new("mouse".into())
                .then(PointerAction::MoveToElement { element: canvas, duration: None, x: 0.0, y: 0.0 })
                .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT })
                .then(PointerAction::MoveBy { duration: Some(Duration::from_millis(300)), x: 150.0, y: 0.0 })
                .then(PointerAction::Up { button: MOUSE_BUTTON_LEFT });
            browser.client().perform_actions(drag).await
        })
        .unwrap();
    let turned = browser.eval("camera.yaw").as_f64().unwrap();
    assert!((yaw - turned - 1.5).abs() < 0.2, "a 150-pixel drag turns the camera 1.5 rad: {yaw} -> {turned}");
    browser.screenshot("tabletop-turned");
    // The page's frame rate and the session's control rate over 3 s, reported (not asserted:
    // the machine's load is not the code's).
    let (steps, start) = (browser.text("steps").parse::<f64>().unwrap(), Instant::now());
    std::thread::sleep(Duration::from_secs(3));
    let rate = (browser.text("steps").parse::<f64>().unwrap() - steps) / start.elapsed().as_secs_f64();
    eprintln!("tabletop page: {} frames/s; control loop {rate:.1} steps/s", browser.text("fps"));

    // Ctrl-C in the terminal ends the session; its record is whole and replays exactly.
    let status = Command::new("kill").args(["-INT", &server.id().to_string()]).status().unwrap();
    assert!(status.success());
    let log = ended(server);
    assert!(log.contains("Ctrl-C: ending the session"), "{log}");
    browser.wait_until("document.getElementById('state').textContent.includes('ended')");
    assert!(states(&record).len() > 20, "the session was recorded");
    // The replay wrote the film the session wrote, byte for byte.
    let film = PathBuf::from(&out).join("replays/web.json");
    let written = std::fs::read(&film).unwrap();
    replays_exactly(&base, &record);
    assert!(std::fs::read(&film).unwrap() == written, "the replay's film is the session's");
    report_replays(&browser, &config, &out, "tabletop");
    assert_eq!(browser.eval("document.querySelector('figure.replay canvas') !== null"), json!(true));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tennis_page_plays_a_game_that_counts_for_its_player_in_fig_13() {
    let dir = scratch("web-tennis");
    let (config, out) = small_run(&dir, "tennis");
    let port = free_port();
    let record = dir.join("game.jsonl").to_string_lossy().into_owned();
    let args = ["play", "--config", &config, "--out", &out, "--agent", "3r", "--games", "1", "--player", "webplayer"];
    let server = serve(&[&args[..], &["--record", &record]].concat(), port);
    let browser = Browser::start();
    browser.open(port, "tennis");
    browser.eval("window.stickY = -0.3");
    browser.wait_until("document.getElementById('source').textContent === 'gamepad'");
    let log = ended(server);
    assert!(log.contains("games: 1 ended"), "{log}");

    let saved = read_json(&PathBuf::from(&out).join("people/webplayer.json"));
    let games = saved["games"].as_array().unwrap();
    assert_eq!(games.len(), 1);
    assert_eq!((games[0]["agent"].as_str(), games[0]["driver"].as_str()), (Some("student aim/3r"), Some("web")));
    let o = tsl(&["eval", "--config", &config, "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = read_json(&PathBuf::from(&out).join("summary.json"));
    assert_eq!(summary["people"]["webplayer"]["games"]["student aim/3r"], 1);
    let fig = std::fs::read_to_string(PathBuf::from(&out).join("plots/assist_bounces.svg")).unwrap();
    assert!(fig.contains("person webplayer"), "Fig. 13 has the web player's group");
    report_replays(&browser, &config, &out, "tennis");
    std::fs::remove_dir_all(&dir).ok();
}
