//! `tsl`: the command line of the Task-Specific Loss toolkit. It parses arguments, loads the
//! config and calls one pipeline function per subcommand; all the work lives in the library
//! crates (see `tsl-pipeline`).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use tsl_models::DeviceKind;
use tsl_pipeline::{AnyConfig, Context, TennisRun, stages};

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
    /// Evaluate students (all of the config's by default) and write summary.json, figures, report.html;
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
    /// Tennis: expert training, its evaluation, its dataset).
    Run(Common),
    /// Time the hot loops (cVAE step, TSL step, batch-64 inference).
    Bench {
        #[arg(long, default_value = "ndarray")]
        device: DeviceKind,
        /// Timed steps after warm-up.
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
}

/// A loaded run of either task.
enum Run {
    Circle(Context),
    Tennis(Context<TennisRun>),
}

fn context(common: &Common) -> Result<Run> {
    let (out, seed, device) = (common.out.as_deref(), common.seed, common.device);
    Ok(match AnyConfig::load(&common.config)? {
        AnyConfig::Circle(config) => Run::Circle(Context::new(config, out, seed, device)),
        AnyConfig::Tennis(config) => Run::Tennis(Context::new(config, out, seed, device)),
    })
}

fn circle(common: &Common, command: &str) -> Result<Context> {
    match context(common)? {
        Run::Circle(ctx) => Ok(ctx),
        Run::Tennis(ctx) => anyhow::bail!(
            "{}: `tsl {command}` is not built for the Tennis task yet (it has train-expert, gen-expert, \
             eval --expert, run)",
            ctx.config.path.display()
        ),
    }
}

fn tennis(common: &Common, command: &str) -> Result<Context<TennisRun>> {
    match context(common)? {
        Run::Tennis(ctx) => Ok(ctx),
        Run::Circle(ctx) => anyhow::bail!(
            "{}: field `task`: `tsl {command}` needs a Tennis config (task = \"tennis\"), e.g. configs/tennis.toml",
            ctx.config.path.display()
        ),
    }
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

fn print_dataset(r: &stages::TennisDatasetRecord) {
    eprintln!(
        "expert dataset: {} samples from {} games, {} shots per impact-height bin (of {:?}), {:.1} s",
        r.samples, r.games, r.kept_per_bin, r.shots_per_bin, r.seconds
    );
}

fn main_result() -> Result<()> {
    match Cli::parse().command {
        Command::TrainExpert { common, restart } => {
            print_training(&stages::train_expert(&tennis(&common, "train-expert")?, restart)?)
        }
        Command::GenExpert(c) => match context(&c)? {
            Run::Circle(ctx) => {
                let record = stages::gen_expert(&ctx)?;
                eprintln!("expert: {} samples in {:.2} s", record.samples, record.seconds);
            }
            Run::Tennis(ctx) => print_dataset(&stages::gen_tennis_dataset(&ctx)?),
        },
        Command::TrainTeacher(c) => {
            let record = stages::train_teacher(&circle(&c, "train-teacher")?)?;
            eprintln!(
                "teacher: reconstruction {:.4}, KL {:.4}, {:.1} s",
                record.final_reconstruction_loss, record.final_kl, record.seconds
            );
        }
        Command::Transfer { common, student } => {
            let record = stages::transfer(&circle(&common, "transfer")?, &student)?;
            eprintln!("transfer {student}: final TSL loss {:.3e}, {:.1} s", record.final_loss, record.seconds);
        }
        Command::Eval { common, student, expert } => {
            if expert {
                let ctx = tennis(&common, "eval --expert")?;
                return print_expert(&ctx, &stages::eval_expert(&ctx)?);
            }
            let ctx = circle(&common, "eval")?;
            let students = match student {
                Some(s) => vec![s],
                None => ctx.config.config.students.keys().cloned().collect(),
            };
            print_json(&stages::eval(&ctx, &students)?)?;
        }
        Command::Run(c) => match context(&c)? {
            Run::Circle(ctx) => {
                let summary = stages::run(&ctx)?;
                print_json(&summary)?;
                eprintln!("wrote {}", ctx.dir.report().display());
            }
            Run::Tennis(ctx) => {
                let (training, report, dataset) = stages::run_tennis(&ctx)?;
                print_training(&training);
                print_expert(&ctx, &report)?;
                print_dataset(&dataset);
            }
        },
        Command::Bench { device, steps, json } => {
            let result = tsl_pipeline::bench::run(device, steps)?;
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
