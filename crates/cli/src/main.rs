//! `tsl`: the command line of the Task-Specific Loss toolkit. It parses arguments, loads the
//! config and calls one pipeline function per subcommand; all the work lives in the library
//! crates (see `tsl-pipeline`).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use tsl_models::DeviceKind;
use tsl_pipeline::{Context, TaskRun, TennisRun, stages};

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
    /// Tennis: expert training, its evaluation, its datasets, the teachers, the assistive games).
    Run(Common),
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

fn open(common: &Common) -> Result<TaskRun> {
    TaskRun::open(&common.config, common.out.as_deref(), common.seed, common.device)
}

fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

fn print_training(r: &stages::ExpertTrainingRecord) {
    eprintln!(
        "expert: {} env steps in {:.1} s ({:.0} env steps/s), training return {:.1}",
        r.env_steps,
        r.train_s,
        r.env_steps_per_s,
        r.final_training_return.unwrap_or(f64::NAN)
    );
}

fn print_expert(ctx: &Context<TennisRun>, report: &stages::ExpertReport) -> Result<()> {
    print_json(report)?;
    eprintln!("wrote {} and {}", ctx.dir.expert_report().display(), ctx.dir.root().join("plots").display());
    Ok(())
}

fn main_result() -> Result<()> {
    match Cli::parse().command {
        Command::TrainExpert { common, restart } => {
            print_training(&stages::train_expert(open(&common)?.tennis("train-expert")?, restart)?)
        }
        Command::GenExpert(c) => eprintln!("{}", open(&c)?.gen_expert()?),
        Command::TrainTeacher(c) => eprintln!("{}", open(&c)?.train_teacher()?),
        Command::Transfer { common, student } => eprintln!("{}", open(&common)?.transfer(&student)?),
        Command::Eval { common, student, expert } => {
            let run = open(&common)?;
            if expert {
                let ctx = run.tennis("eval --expert")?;
                return print_expert(ctx, &stages::eval_expert(ctx)?);
            }
            print_json(&run.eval(student.as_deref())?)?;
            eprintln!("wrote {}", run.report_path().display());
        }
        Command::Run(c) => {
            let run = open(&c)?;
            print_json(&run.run()?)?;
            eprintln!("wrote {}", run.report_path().display());
        }
        Command::Bench { device, steps, threads, json } => {
            let result = tsl_pipeline::bench::run(device, steps, threads)?;
            if json {
                println!("{}", serde_json::to_string(&result)?);
            } else {
                print_json(&result)?;
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match main_result() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the outermost context first, then the causes.
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("error: {}", chain.join(": "));
            ExitCode::FAILURE
        }
    }
}
