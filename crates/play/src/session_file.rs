//! The files of a session: a recording (JSON lines: the header, then one [`Tick`] per input),
//! its replay, and a script of codes.
//!
//! A recording is streamed to `FILE.partial` and renamed to `FILE` when the session ends, so a
//! crash leaves a readable partial file and never a truncated `FILE`.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use tsl_assist::{LiveInput, RecordedTick, SESSION_FORMAT, SessionHeader, Tick};

/// A recording being written.
pub struct Recorder {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<File>,
}

impl Recorder {
    pub fn create(path: &Path, header: &SessionHeader) -> Result<Self> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).with_context(|| format!("{}: creating its folder", path.display()))?;
        }
        let mut name = path.file_name().unwrap_or_default().to_os_string();
        name.push(".partial");
        let partial = path.with_file_name(name);
        let file = File::create(&partial).with_context(|| format!("{}: creating it", partial.display()))?;
        let mut recorder = Self { path: path.to_path_buf(), partial, out: BufWriter::new(file) };
        recorder.line(header)?;
        Ok(recorder)
    }

    pub fn tick(&mut self, tick: &Tick) -> Result<()> {
        self.line(tick)
    }

    fn line<T: serde::Serialize>(&mut self, value: &T) -> Result<()> {
        serde_json::to_writer(&mut self.out, value)?;
        self.out.write_all(b"\n").with_context(|| format!("{}: writing", self.partial.display()))
    }

    /// Flushes and moves the recording to its name.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.out.flush().with_context(|| format!("{}: writing", self.partial.display()))?;
        self.out.get_ref().sync_all().with_context(|| format!("{}: writing", self.partial.display()))?;
        std::fs::rename(&self.partial, &self.path).with_context(|| format!("{}: renaming", self.partial.display()))?;
        Ok(self.path)
    }
}

/// A recording read back: its header and every tick, with their line numbers.
pub struct Recording {
    pub path: PathBuf,
    pub header: SessionHeader,
    pub ticks: Vec<(usize, RecordedTick)>,
}

impl Recording {
    pub fn read(path: &Path) -> Result<Self> {
        let file = File::open(path).with_context(|| format!("{}: opening the recording", path.display()))?;
        let mut lines = BufReader::new(file).lines().enumerate();
        let (_, first) = lines.next().with_context(|| format!("{}: line 1: empty file, no header", path.display()))?;
        let header: SessionHeader = serde_json::from_str(&first?)
            .with_context(|| format!("{}: line 1: not a `tsl play` recording header", path.display()))?;
        if header.tsl_play != SESSION_FORMAT {
            bail!(
                "{}: line 1: field `tsl_play`: format {} (this build reads {SESSION_FORMAT})",
                path.display(),
                header.tsl_play
            );
        }
        let mut ticks = Vec::new();
        for (i, line) in lines {
            let line = line.with_context(|| format!("{}: line {}", path.display(), i + 1))?;
            if line.trim().is_empty() {
                continue;
            }
            let tick = serde_json::from_str(&line).with_context(|| format!("{}: line {}", path.display(), i + 1))?;
            ticks.push((i + 1, tick));
        }
        Ok(Self { path: path.to_path_buf(), header, ticks })
    }

    /// Refuses a recording made with another config, seed, task or start than `header`.
    pub fn check(&self, header: &SessionHeader) -> Result<()> {
        let h = &self.header;
        let fields: [(&str, String, String); 5] = [
            ("task", h.task.clone(), header.task.clone()),
            ("config_hash", h.config_hash.clone(), header.config_hash.clone()),
            ("seed", h.seed.to_string(), header.seed.to_string()),
            ("agent", h.agent.clone(), header.agent.clone()),
            ("ghost", h.ghost.to_string(), header.ghost.to_string()),
        ];
        for (field, recorded, now) in fields {
            if recorded != now {
                bail!(
                    "{}: line 1: field `{field}`: recorded with `{recorded}`, this session has `{now}` (replay with the same config, --seed, --agent and --ghost)",
                    self.path.display()
                );
            }
        }
        Ok(())
    }
}

/// A script: codes to hold for a number of steps, resets and switches, one per line.
///
/// ```text
/// # steps  z...        hold z for that many control steps
/// 40  0.5 -0.2
/// reset                a new start (or a new game)
/// switch teacher       hand control to another agent
/// ```
pub fn read_script(path: &Path, latent: usize) -> Result<Vec<LiveInput>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: reading the script", path.display()))?;
    let mut inputs = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let at = || format!("{}: line {}", path.display(), i + 1);
        let words: Vec<&str> = line.split('#').next().unwrap_or("").split_whitespace().collect();
        match words.as_slice() {
            [] => {}
            ["reset"] => inputs.push(LiveInput::Reset),
            // Agents' names may have spaces (`student aim/3r`): the rest of the line.
            ["switch", agent @ ..] if !agent.is_empty() => inputs.push(LiveInput::Switch { agent: agent.join(" ") }),
            [steps, codes @ ..] => {
                let steps: usize = steps.parse().with_context(|| format!("{}: `{steps}` is not a step count", at()))?;
                if codes.len() != latent {
                    bail!("{}: {} codes after the step count; this scene's z has {latent}", at(), codes.len());
                }
                let z = codes
                    .iter()
                    .map(|c| c.parse::<f64>().ok().filter(|v| v.is_finite()))
                    .collect::<Option<Vec<f64>>>()
                    .with_context(|| format!("{}: the codes must be finite numbers", at()))?;
                inputs.extend(std::iter::repeat_n(LiveInput::Step { z }, steps));
            }
        }
    }
    Ok(inputs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_assist::tagged_state;

    /// A scene's state as the arm scenes record it.
    #[derive(serde::Serialize)]
    struct ArmState {
        agent: String,
        q: Vec<f64>,
    }

    fn state(q1: f64) -> String {
        tagged_state("arm", &ArmState { agent: "4r".into(), q: vec![0.1, q1] })
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("tsl-play-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn header() -> SessionHeader {
        SessionHeader {
            tsl_play: SESSION_FORMAT,
            task: "arm".into(),
            config_hash: "abc".into(),
            seed: 3,
            agent: "4r".into(),
            ghost: false,
        }
    }

    #[test]
    fn a_script_holds_codes_for_steps_and_names_the_line_of_a_mistake() {
        let dir = scratch("script");
        let path = dir.join("s.txt");
        std::fs::write(&path, "# hold\n2 0.5 -1   # two steps\n\nreset\nswitch student aim/3r\n1 0 1e-1\n").unwrap();
        let step = |a: f64, b: f64| LiveInput::Step { z: vec![a, b] };
        assert_eq!(
            read_script(&path, 2).unwrap(),
            [
                step(0.5, -1.0),
                step(0.5, -1.0),
                LiveInput::Reset,
                LiveInput::Switch { agent: "student aim/3r".into() },
                step(0.0, 0.1)
            ]
        );
        for (text, error) in [
            ("1 0.5\n", "line 1: 1 codes after the step count; this scene's z has 2"),
            ("\nx 0 0\n", "line 2: `x` is not a step count"),
            ("1 0 nan\n", "line 1: the codes must be finite numbers"),
        ] {
            std::fs::write(&path, text).unwrap();
            let e = format!("{:#}", read_script(&path, 2).unwrap_err());
            assert!(e.contains(error), "{e}");
        }
    }

    #[test]
    fn a_recording_is_partial_until_finished_and_refuses_another_session() {
        let dir = scratch("record");
        let path = dir.join("r.jsonl");
        let mut recorder = Recorder::create(&path, &header()).unwrap();
        let recorded = state(1.0 / 3.0);
        let raw = serde_json::value::RawValue::from_string(recorded.clone()).unwrap();
        let tick = Tick { input: LiveInput::Step { z: vec![0.30000000000000004, -0.1] }, state: raw };
        recorder.tick(&tick).unwrap();
        assert!(!path.exists() && dir.join("r.jsonl.partial").exists(), "only the partial file while recording");
        assert_eq!(recorder.finish().unwrap(), path);
        assert!(!dir.join("r.jsonl.partial").exists());

        let recording = Recording::read(&path).unwrap();
        assert_eq!(recording.header, header());
        let (line, read) = &recording.ticks[0];
        assert_eq!(*line, 2);
        assert_eq!(read.input, tick.input, "codes are read back bit for bit");
        assert!(read.matches(&recorded));
        assert!(!read.matches(&state(1.0 / 3.0 + 1e-16)));

        recording.check(&header()).unwrap();
        let e = recording.check(&SessionHeader { seed: 4, ..header() }).unwrap_err().to_string();
        assert!(e.contains("r.jsonl: line 1: field `seed`: recorded with `3`, this session has `4`"), "{e}");
        std::fs::write(&path, "{\"tsl_play\": 9}\n").unwrap();
        assert!(format!("{:#}", Recording::read(&path).err().unwrap()).contains("line 1"));
    }
}
