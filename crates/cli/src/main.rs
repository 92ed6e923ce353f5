//! `tsl`: the command line of the Task-Specific Loss toolkit. It parses arguments, loads the
//! config and calls one pipeline function per subcommand; all the work lives in the library
//! crates (see `tsl-pipeline`).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use tsl_models::DeviceKind;
use tsl_pipeline::{Context, LoadedConfig, stages};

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
    /// Roll out the teacher's IK expert into a dataset.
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
    /// Evaluate students (all of the config's by default) and write summary.json, figures, report.html.
    Eval {
        #[command(flatten)]
        common: Common,
        #[arg(long)]
        student: Option<String>,
    },
    /// Every stage in order, including the direct-VAE comparison.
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

fn context(common: &Common) -> Result<Context> {
    let config = LoadedConfig::load(&common.config)?;
    Ok(Context::new(config, common.out.as_deref(), common.seed, common.device))
}

fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

fn main_result() -> Result<()> {
    match Cli::parse().command {
        Command::GenExpert(c) => {
            let record = stages::gen_expert(&context(&c)?)?;
            eprintln!("expert: {} samples in {:.2} s", record.samples, record.seconds);
        }
        Command::TrainTeacher(c) => {
            let record = stages::train_teacher(&context(&c)?)?;
            eprintln!(
                "teacher: reconstruction {:.4}, KL {:.4}, {:.1} s",
                record.final_reconstruction_loss, record.final_kl, record.seconds
            );
        }
        Command::Transfer { common, student } => {
            let record = stages::transfer(&context(&common)?, &student)?;
            eprintln!("transfer {student}: final TSL loss {:.3e}, {:.1} s", record.final_loss, record.seconds);
        }
        Command::Eval { common, student } => {
            let ctx = context(&common)?;
            let students = match student {
                Some(s) => vec![s],
                None => ctx.config.config.students.keys().cloned().collect(),
            };
            print_json(&stages::eval(&ctx, &students)?)?;
        }
        Command::Run(c) => {
            let ctx = context(&c)?;
            let summary = stages::run(&ctx)?;
            print_json(&summary)?;
            eprintln!("wrote {}", ctx.dir.report().display());
        }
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
