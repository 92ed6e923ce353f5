//! The decoders of a Tennis run as agents, under the names the records and figures give them:
//! each teacher kind's (`teacher aim`), its students' (`student aim/3r`) and the random
//! baselines (`random init 3r`), loaded and checked against the config.

use anyhow::Result;
use burn::tensor::Device;
use tsl_models::{Decoder, DenseMlp, Expectation, MlpShape, load_decoder};
use tsl_pipeline::layout::RunDir;
use tsl_pipeline::require;
use tsl_pipeline::settings::Loaded;

use crate::assistive::agent::DecoderAgent;
use crate::config::TennisRun;
use crate::paths::TennisPaths;
use crate::records::Context;
pub use crate::records::{RANDOM_INIT, agent_name, random_student_name, student_name};

pub(crate) fn load_teacher_agent(ctx: &Context, kind: &str, device: &Device) -> Result<(Decoder, DecoderAgent)> {
    teacher_in(&ctx.config, &ctx.dir, kind, device)
}

/// The frozen teacher `kind` of the run in `run` as an agent (for the analysis examples; its
/// checkpoint is checked against the config's teacher robot), on the CPU.
pub fn run_teacher_agent(loaded: &Loaded<TennisRun>, run: &std::path::Path, kind: &str) -> Result<DecoderAgent> {
    let device = tsl_models::DeviceKind::Ndarray.device()?;
    Ok(teacher_in(loaded, &RunDir::new(run), kind, &device)?.1)
}

/// Teacher `kind` of the run folder `dir`, checked against `loaded`'s teacher robot.
fn teacher_in(
    loaded: &Loaded<TennisRun>,
    dir: &RunDir,
    kind: &str,
    device: &Device,
) -> Result<(Decoder, DecoderAgent)> {
    let cfg = &loaded.config;
    let command = format!("train-teacher --config {}", loaded.path.display());
    load_agent(&dir.tennis_teacher(kind), &command, &cfg.teacher.robot, &cfg.teacher.links, device)
}

/// A Tennis decoder checkpoint of robot `robot` with `links` as an agent: a missing file names
/// `command`, a checkpoint of another task or robot or of the wrong widths is refused.
pub(crate) fn load_agent(
    path: &std::path::Path,
    command: &str,
    robot: &str,
    links: &[f64],
    device: &Device,
) -> Result<(Decoder, DecoderAgent)> {
    require(path, command)?;
    let expect = Expectation { task: Some("tennis"), robot: Some(robot), links: Some(links) };
    let (decoder, _) = load_decoder(path, &expect, device)?;
    let agent = DecoderAgent::new(DenseMlp::from_mlp(decoder.mlp()), links.len())
        .map_err(|e| anyhow::anyhow!("{}: field `architecture`: {e}", path.display()))?;
    Ok((decoder, agent))
}

/// A randomly initialised decoder of student `name`'s shape: the baseline of its rows.
pub(crate) fn random_student_agent(ctx: &Context, name: &str, device: &Device) -> Result<DecoderAgent> {
    let cfg = ctx.settings();
    let ns = cfg.student_robot(name)?.arm.dof();
    device.seed(ctx.seed_for(&format!("random init tennis {name}")));
    let random = Decoder::new(&MlpShape::new(1 + DecoderAgent::state_dim(ns), &cfg.transfer.hidden, ns), device);
    DecoderAgent::new(DenseMlp::from_mlp(random.mlp()), ns).map_err(anyhow::Error::msg)
}

/// Student `name` of teacher `kind` as a Tennis agent, refusing a checkpoint of another robot.
pub(crate) fn load_student_agent(ctx: &Context, kind: &str, name: &str) -> Result<DecoderAgent> {
    let robot = ctx.settings().student_robot(name)?;
    let command = format!("transfer --config {} --student {name}", ctx.config.path.display());
    let path = ctx.dir.tennis_student(kind, name);
    Ok(load_agent(&path, &command, name, robot.arm.chain.links(), &ctx.device()?)?.1)
}
