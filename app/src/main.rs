//! `tsl`: the command line of the Task-Specific Loss toolkit. It parses arguments, opens the
//! config through the registry of tasks (`tsl_cli::open`) and calls one method of the task's run
//! per subcommand; all the work lives in the task folders and the library crates.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context as _, Result};
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use tsl_models::DeviceKind;
use tsl_pipeline::{Extra, Overrides, SceneRequest, StudentJobs, TaskRun};

/// Burn's CPU backends allocate a fresh output buffer for every tensor operation; with glibc's
/// allocator each 1 MB buffer of a 4096 x 64 batch is a new mmap, page-faulted and zeroed, then
/// unmapped. mimalloc keeps the freed pages for the next operation.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "tsl",
    version,
    about = "Transfer a learned robot skill to a differently built robot with the Task-Specific Loss"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Args)]
struct Common {
    /// The TOML run configuration.
    #[arg(long, default_value = "configs/circle.toml")]
    config: PathBuf,
    /// Output folder (default: the config's `out`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Seed of the run (default: the config's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Compute backend: ndarray, flex (or wgpu, cuda when built with those features).
    #[arg(long)]
    device: Option<DeviceKind>,
}

#[derive(Subcommand)]
enum Command {
    /// Train the RL expert of a Tennis config (PPO; resumes from its checkpoint when stopped).
    TrainExpert {
        #[command(flatten)]
        common: Common,
        /// Train anew, ignoring (and then overwriting) an existing checkpoint.
        #[arg(long)]
        restart: bool,
    },
    /// Roll out the teacher's expert into a dataset (Circle: IK; Tennis: the trained policy,
    /// balanced over impact heights).
    GenExpert(Common),
    /// Train the teacher conditional VAE on the expert dataset.
    TrainTeacher(Common),
    /// Distil the frozen teacher decoder into a student decoder with the TSL.
    Transfer {
        #[command(flatten)]
        common: Common,
        /// The student's name in the config's [students] tables, e.g. 4r.
        #[arg(long)]
        student: String,
    },
    /// The CoachGAN baseline on Tennis (the paper's Sect. 3): the expert's contacts, the teacher
    /// GAN (once), the student generator against its frozen critic, and their tests beside the
    /// TSL students on the same serves.
    Coachgan {
        #[command(flatten)]
        common: Common,
        /// The student's name in the config's [students] tables, e.g. 3r.
        #[arg(long)]
        student: String,
    },
    /// PPO on a Tennis student robot from its TSL decoder (boost) against PPO from scratch, with
    /// the expert's settings and several seeds ([boost]); resumes a stopped run.
    Boost {
        #[command(flatten)]
        common: Common,
        /// The student's name in the config's [students] tables, e.g. 3r.
        #[arg(long)]
        student: String,
    },
    /// Evaluate and write summary.json, figures, report.html (Circle: the students, all of the
    /// config's by default; Tennis: the teachers in the assistive games with scripted players);
    /// with --expert (Tennis), evaluate the RL expert and write expert.json and its figures.
    Eval {
        #[command(flatten)]
        common: Common,
        #[arg(long)]
        student: Option<String>,
        #[arg(long)]
        expert: bool,
    },
    /// Every stage in order (Circle: expert, teacher, transfers, direct VAEs, evaluation;
    /// Tennis: expert training, its evaluation, its datasets, the teachers, the students, boost,
    /// the assistive games, CoachGAN).
    Run {
        #[command(flatten)]
        common: Common,
        /// Circle students trained at once, each in a `tsl transfer` process of its own (1: one
        /// after the other in this process; default: one per core). Their weights are the same
        /// either way.
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
    },
    /// Steer an agent with z in the terminal: Circle, the arrow keys (or WASD) move a 2-D z;
    /// Tennis, up/down a 1-D z, at the game's 50 Hz. Space pauses, r resets, tab switches agent,
    /// q quits.
    Play(PlayArgs),
    /// Time the hot loops (cVAE step, TSL step, batch-64 inference).
    Bench {
        #[arg(long, default_value = "ndarray")]
        device: DeviceKind,
        /// Timed steps after warm-up.
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// Threads of one cVAE, TSL or PPO minibatch step (the batch split on forked graphs; 1: one pass).
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
struct PlayArgs {
    #[command(flatten)]
    common: Common,
    /// `teacher`, a student's name (`4r`, `3r`, `5r`) or `random-NAME` (an untrained decoder).
    #[arg(long, default_value = "teacher")]
    agent: String,
    /// Circle: draw the teacher driven by the same z beside the agent (the only value: teacher).
    #[arg(long, value_parser = ["teacher"])]
    ghost: Option<String>,
    /// Tennis: the teacher kind whose decoder and students play (default: the config's first).
    #[arg(long)]
    teacher: Option<String>,
    /// Write the session (the input and the state after it, per step) as JSON lines; its film
    /// (also a replay's) goes to OUT/replays/NAME.json for report.html.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Play a recording back, checking every recorded state.
    #[arg(long, conflicts_with = "script")]
    replay: Option<PathBuf>,
    /// Drive z from a script: lines `STEPS Z...`, `reset`, `switch AGENT`.
    #[arg(long)]
    script: Option<PathBuf>,
    /// No terminal: a script or a replay runs at full speed (the default when standard output
    /// is not a terminal).
    #[arg(long, conflicts_with = "web")]
    headless: bool,
    /// Steer in a browser instead of the terminal: a page on 127.0.0.1, with a gamepad, the
    /// mouse or the keys.
    #[arg(long, conflicts_with_all = ["script", "replay"])]
    web: bool,
    /// The page's port on 127.0.0.1 (0: any free one, printed at the start).
    #[arg(long, requires = "web", default_value_t = 8765)]
    port: u16,
    /// Quit after this many seconds.
    #[arg(long)]
    seconds: Option<f64>,
    /// Tennis: play this many games, then save them as `--player`'s for `tsl eval`.
    #[arg(long, requires = "player")]
    games: Option<usize>,
    /// Tennis: the person's name in the study (letters, digits, `-`, `_`).
    #[arg(long, requires = "games", conflicts_with = "replay")]
    player: Option<String>,
}

fn play(args: PlayArgs) -> Result<()> {
    use std::io::IsTerminal;
    use tsl_play::{Driver, PlayOptions};
    let run = open(&args.common)?;
    let request = SceneRequest {
        agent: &args.agent,
        ghost: args.ghost.is_some(),
        teacher: args.teacher.as_deref(),
        player: args.player.as_deref(),
    };
    let mut setup = run.live_scene(request)?;
    let driver = match (&args.script, &args.replay) {
        (Some(path), _) => Driver::Script(path.clone()),
        (_, Some(path)) => Driver::Replay(path.clone()),
        _ if args.web => Driver::Web(args.port),
        _ => Driver::Keyboard,
    };
    let live = matches!(driver, Driver::Keyboard | Driver::Web(_));
    let headless = args.headless || (!live && !std::io::stdout().is_terminal());
    // A recorded or replayed session's film goes to RUN/replays/, which report.html plays back.
    let film = args
        .record
        .as_ref()
        .or(args.replay.as_ref())
        .and_then(|p| p.file_stem())
        .map(|stem| run.root().join("replays").join(format!("{}.json", stem.to_string_lossy())));
    let options = PlayOptions { driver, record: args.record, headless, seconds: args.seconds, games: args.games, film };
    let outcome = tsl_play::play(setup.scene.as_mut(), &setup.header, &options)?;
    eprintln!(
        "{} steps in {:.1} s; {} frames ({:.1} frames/s)",
        outcome.steps,
        outcome.seconds,
        outcome.frames,
        outcome.frames_per_second()
    );
    if let Some(n) = outcome.replayed {
        eprintln!("replay: {n} recorded states reproduced exactly");
    }
    if let Some(path) = &outcome.recording {
        eprintln!("wrote {}", path.display());
    }
    if let Some(line) = setup.scene.closing_line() {
        eprintln!("{line}");
    }
    if let Some(player) = &args.player {
        let driver = options.driver.name();
        // The session only reads the run folder; saving the games writes into it.
        let _lock = run.lock(&format!("play --player {player}"))?;
        let scene = setup.scene.as_ref();
        eprintln!("{}", run.extra(Extra::SavePlayed { player, scene, driver })?.line);
    }
    Ok(())
}

fn open(common: &Common) -> Result<Box<dyn TaskRun>> {
    let overrides = Overrides { out: common.out.as_deref(), seed: common.seed, device: common.device };
    tsl_cli::open(&common.config, overrides)
}

fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// Opens the run and takes its folder's writer lock, named after the command line.
fn open_writer(common: &Common) -> Result<(Box<dyn TaskRun>, tsl_artifacts::FolderLock)> {
    let run = open(common)?;
    let command: Vec<String> = std::env::args().skip(1).collect();
    let lock = run.lock(&command.join(" "))?;
    Ok((run, lock))
}

fn main_result() -> Result<()> {
    // A student's transfer that `tsl run` started ends with it.
    tsl_pipeline::exit_with_parent();
    let matches = Cli::command().after_help(tsl_cli::extras_help()).get_matches();
    match Cli::from_arg_matches(&matches)?.command {
        Command::TrainExpert { common, restart } => {
            let (run, _lock) = open_writer(&common)?;
            eprintln!("{}", run.extra(Extra::TrainExpert { restart })?.line);
        }
        Command::GenExpert(c) => {
            let (run, _lock) = open_writer(&c)?;
            eprintln!("{}", run.gen_expert()?);
        }
        Command::TrainTeacher(c) => {
            let (run, _lock) = open_writer(&c)?;
            eprintln!("{}", run.train_teacher()?);
        }
        Command::Transfer { common, student } => {
            let (run, _lock) = open_writer(&common)?;
            eprintln!("{}", run.transfer(&student)?);
        }
        Command::Coachgan { common, student } => {
            let (run, _lock) = open_writer(&common)?;
            eprintln!("{}", run.extra(Extra::Coachgan { student: &student })?.line);
        }
        Command::Boost { common, student } => {
            let (run, _lock) = open_writer(&common)?;
            eprintln!("{}", run.extra(Extra::Boost { student: &student })?.line);
        }
        Command::Eval { common, student, expert } => {
            let (run, _lock) = open_writer(&common)?;
            if expert {
                let done = run.extra(Extra::EvalExpert)?;
                if let Some(report) = &done.report {
                    print_json(report)?;
                }
                eprintln!("{}", done.line);
                return Ok(());
            }
            print_json(&run.eval(student.as_deref())?)?;
            eprintln!("wrote {}", run.report_path().display());
        }
        Command::Run { common, jobs } => {
            let (run, lock) = open_writer(&common)?;
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            let at_once = jobs.map_or(cores, usize::from);
            let students = if at_once == 1 {
                StudentJobs::InTurn
            } else {
                let (key, line) = lock.lend();
                let exe = std::env::current_exe().context("the path of this tsl binary")?;
                StudentJobs::Processes { exe, env: vec![(key.to_string(), line)], at_once }
            };
            print_json(&run.run(&students)?)?;
            eprintln!("wrote {}", run.report_path().display());
        }
        Command::Play(args) => play(args)?,
        Command::Bench { device, steps, threads, json } => {
            let result = tsl_cli::bench::run(device, steps, threads)?;
            if json {
                println!("{}", serde_json::to_string(&result)?);
            } else {
                print_json(&result)?;
            }
        }
    }
    Ok(())
}

/// The error in one line: the outermost context first, then the causes, each cause left out when
/// the message before it already ends with it (errors that print their source, such as a file's
/// I/O error, would otherwise say it twice).
fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain().map(|c| c.to_string()) {
        if line.is_empty() {
            line = cause;
        } else if !line.ends_with(&cause) {
            line = format!("{line}: {cause}");
        }
    }
    line
}

fn main() -> ExitCode {
    match main_result() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::FAILURE
        }
    }
}
