//! `tsl coachgan --student NAME`: the CoachGAN baseline (the paper's Sect. 3) on Tennis, measured
//! beside the TSL students on the same serves.
//!
//! 1. The ISV data (`coachgan/isv.json`, made once): the 4R expert plays `games` whole games and
//!    `heldout_games` others (other serves); each bat contact after the ball crossed the line
//!    x = `line_x` gives (ball configuration at the line, bat tip at the contact).
//! 2. The teacher pair (`coachgan/teacher_{generator,critic}.json`, made once) on the first set.
//! 3. The student generator, against the frozen critic alone, through the student's FK.
//! 4. On the held-out contacts: the distance between the best of K proposals (by the critic) and
//!    the expert's real contact, / L, for the teacher, the student and an untrained student;
//!    on `serves` new serves: the interception test, beside the TSL students' first return (the
//!    `const` player, as in Fig. 13) and the expert's; Fig. 2's critic heat map.

use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::module::Module;
use serde::{Deserialize, Serialize};
use tsl_kinematics::PlanarChain;
use tsl_models::{
    Architecture, CheckpointMeta, Decoder, DenseMlp, Expectation, StepRecord, load_decoder, save_checkpoint,
};
use tsl_pipeline::seconds;
use tsl_report::{HeatGrid, Overlay, heat_map, line_chart, percentiles};
use tsl_rng::Rng;

use crate::agents::{load_student_agent, student_name};
use crate::assistive::scripted_players::{Player, PlayerConfig};
use crate::assistive::seeded_games::play_assisted;
use crate::assistive::z_curve::ZCurve;
use crate::coachgan::isv::{IsvSample, intercept, isv_samples};
use crate::coachgan::{
    CRITIC_LOSS, CoachGanConfig, GENERATOR_LOSS, IsvData, IsvScale, Proposer, generator_shape, train_student_generator,
    train_teacher_pair,
};
use crate::env::play_games;
use crate::expert::training::load_expert;
use crate::paths::TennisPaths;
use crate::records::{Context, TennisEvalRecord};
use crate::report::epochs;

/// The expert's contacts: the teacher's data and the held-out ones (`coachgan/isv.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IsvFile {
    /// The settings the data was made with: other settings make it anew.
    pub made_with: String,
    pub train: Vec<IsvSample>,
    pub heldout: Vec<IsvSample>,
    pub seconds: f64,
}

/// What training the teacher pair measured (`records/coachgan_teacher.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CoachGanTeacherRecord {
    pub made_with: String,
    pub samples: usize,
    pub scale: IsvScale,
    /// Training the pair (the data aside).
    pub seconds: f64,
    pub critic_loss: Vec<f64>,
    pub generator_loss: Vec<f64>,
}

/// Proposal error p50 and p90 (distance to the expert's contact / L).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct ErrorRow {
    pub p50: f64,
    pub p90: f64,
}

/// What one CoachGAN student measured (`records/coachgan_NAME.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CoachGanStudentRecord {
    pub student: String,
    /// Training the student generator: CoachGAN's transfer time.
    pub seconds: f64,
    pub generator_loss: Vec<f64>,
    pub heldout_contacts: usize,
    pub proposals: usize,
    pub proposal_error: ErrorRow,
    pub random_init_proposal_error: ErrorRow,
    pub teacher_proposal_error: ErrorRow,
    pub serves: usize,
    /// Share of the serves whose ball reached the wall.
    pub interception: f64,
    pub random_init_interception: f64,
    pub teacher_interception: f64,
    /// The TSL student of each teacher kind on the same serves: the share whose first ball came
    /// back to the wall (the `const` player); absent before `tsl eval` gave its z curve.
    pub tsl_first_return: std::collections::BTreeMap<String, f64>,
    /// The PPO expert (it sees the target) on the same serves.
    pub expert_first_return: f64,
}

fn config(ctx: &Context) -> Result<&CoachGanConfig> {
    ctx.settings().coachgan.as_ref().with_context(|| {
        format!(
            "{}: [coachgan]: missing; `tsl coachgan` needs its settings (see configs/tennis.toml)",
            ctx.config.path.display()
        )
    })
}

/// The expert's games gave CoachGAN no contact to learn from.
#[derive(Debug, thiserror::Error)]
#[error("[coachgan]: the expert made no bat contact after the ball crossed line_x = {line_x}")]
pub struct NoContacts {
    pub line_x: f64,
}

fn made_with(c: &CoachGanConfig) -> String {
    format!("line_x {} games {} heldout {}", c.line_x, c.games, c.heldout_games)
}

/// The expert's contacts, made once per setting.
fn isv_file(ctx: &Context, c: &CoachGanConfig) -> Result<IsvFile> {
    let path = ctx.dir.coachgan("isv.json");
    if path.exists() {
        let file: IsvFile = tsl_artifacts::read_json(&path)?;
        if file.made_with == made_with(c) {
            return Ok(file);
        }
    }
    let cfg = ctx.settings();
    let start = Instant::now();
    let (expert, _) = load_expert(ctx)?;
    let chain = cfg.teacher_chain()?;
    let contacts = |games: usize, what: &str| -> Result<Vec<IsvSample>> {
        let mut env = cfg.teacher_env(games, cfg.tennis.max_steps)?;
        let all: Vec<usize> = (0..games).collect();
        let played = play_games(&mut env, ctx.seed_for(what), &all, |obs| expert.act(obs));
        Ok(isv_samples(&played.records, &chain, c.line_x))
    };
    let (train, heldout) = (contacts(c.games, "coachgan games")?, contacts(c.heldout_games, "coachgan heldout")?);
    if train.is_empty() || heldout.is_empty() {
        return Err(NoContacts { line_x: c.line_x }.into());
    }
    let file = IsvFile { made_with: made_with(c), train, heldout, seconds: seconds(start) };
    tsl_artifacts::write_json_atomic(&path, &file)?;
    Ok(file)
}

fn meta(ctx: &Context, robot: &str, links: &[f64], model: &Decoder, trained_by: &str) -> CheckpointMeta {
    CheckpointMeta {
        task: "tennis".into(),
        robot: robot.to_string(),
        links: links.to_vec(),
        latent_dim: model.shape().input() - 4,
        architecture: Architecture::Decoder(model.shape()),
        config_hash: ctx.config.hash.clone(),
        trained_by: trained_by.to_string(),
        weights_file: String::new(),
        weights_hash: String::new(),
    }
}

fn losses(history: &[StepRecord], part: &str) -> Vec<f64> {
    history.iter().map(|r| r.part(part)).collect()
}

/// The teacher pair, trained on `data`'s training contacts once per setting.
fn teacher_pair(
    ctx: &Context,
    c: &CoachGanConfig,
    data: &IsvFile,
) -> Result<(Decoder, Decoder, CoachGanTeacherRecord)> {
    let cfg = ctx.settings();
    let device = ctx.device()?;
    let (robot, links) = (&cfg.teacher.robot, &cfg.teacher.links);
    let paths = [ctx.dir.coachgan("teacher_generator.json"), ctx.dir.coachgan("teacher_critic.json")];
    let record: Option<CoachGanTeacherRecord> = ctx.load_record("coachgan_teacher", "coachgan").ok();
    let key = format!("{} hidden {:?} noise {} teacher {:?}", made_with(c), c.hidden, c.noise_dim, c.teacher);
    if let Some(r) = record.filter(|r| r.made_with == key && paths.iter().all(|p| p.exists())) {
        let expect = Expectation { task: Some("tennis"), robot: Some(robot), links: Some(links) };
        let generator = load_decoder(&paths[0], &expect, &device)?.0;
        let critic = load_decoder(&paths[1], &expect, &device)?.0;
        return Ok((generator, critic, r));
    }
    let data = IsvData::new(&data.train);
    let start = Instant::now();
    let autodiff = device.clone().autodiff();
    let (pair, history) = train_teacher_pair(
        &cfg.teacher_chain()?,
        &data,
        c,
        &autodiff,
        ctx.seed_for("coachgan teacher"),
        &mut ctx.bars.clone(),
    )?;
    let (generator, critic) = (pair.generator.valid(), pair.critic.valid());
    save_checkpoint(&generator, &paths[0], meta(ctx, robot, links, &generator, "coachgan teacher generator"))?;
    save_checkpoint(&critic, &paths[1], meta(ctx, robot, links, &critic, "coachgan teacher critic"))?;
    let record = CoachGanTeacherRecord {
        made_with: key,
        samples: data.len(),
        scale: data.scale,
        seconds: seconds(start),
        critic_loss: losses(&history, CRITIC_LOSS),
        generator_loss: losses(&history, GENERATOR_LOSS),
    };
    ctx.save_record("coachgan_teacher", &record)?;
    let curves = [epochs("critic", &record.critic_loss), epochs("generator", &record.generator_loss)];
    let svg = line_chart("CoachGAN teacher pair: losses per step", "step", "loss", &curves, false)?;
    tsl_artifacts::write_atomic(&ctx.dir.plot("coachgan_teacher_loss"), svg.as_bytes())?;
    Ok((generator, critic, record))
}

fn proposer(
    generator: &Decoder,
    critic: &Decoder,
    chain: &PlanarChain,
    scale: IsvScale,
    c: &CoachGanConfig,
) -> Proposer {
    Proposer {
        generator: DenseMlp::from_mlp(generator.mlp()),
        critic: DenseMlp::from_mlp(critic.mlp()),
        chain: chain.clone(),
        scale,
        noise_dim: c.noise_dim,
    }
}

/// Best-of-K proposal errors / L on the held-out contacts.
fn proposal_error(p: &Proposer, heldout: &[IsvSample], k: usize, length: f64, seed: u64) -> Result<ErrorRow> {
    let mut rng = Rng::seed_from(seed);
    let errors: Vec<f64> = heldout
        .iter()
        .map(|s| {
            let tip = p.propose(&s.ball, k, &mut rng).tip;
            (tip[0] - s.tip[0]).hypot(tip[1] - s.tip[1]) / length
        })
        .collect();
    let q = percentiles(&errors)?;
    Ok(ErrorRow { p50: q.p50, p90: q.p90 })
}

fn share(flags: impl Iterator<Item = bool>) -> f64 {
    let (hit, all) = flags.fold((0usize, 0usize), |(h, a), f| (h + usize::from(f), a + 1));
    hit as f64 / all.max(1) as f64
}

impl CoachGanStudentRecord {
    /// What `tsl coachgan` says of this record of student `student`.
    pub fn describe(&self, student: &str) -> String {
        let tsl: Vec<String> = self.tsl_first_return.iter().map(|(k, v)| format!("TSL {k}/{student} {v:.3}")).collect();
        format!(
            "coachgan {student}: {:.1} s; proposal error / L p50 {:.4} p90 {:.4} (untrained {:.4}, teacher {:.4}); \
             interception {:.3} of {} serves (untrained {:.3}, teacher {:.3}); first return: {}expert {:.3}",
            self.seconds,
            self.proposal_error.p50,
            self.proposal_error.p90,
            self.random_init_proposal_error.p50,
            self.teacher_proposal_error.p50,
            self.interception,
            self.serves,
            self.random_init_interception,
            self.teacher_interception,
            tsl.iter().map(|t| format!("{t}, ")).collect::<String>(),
            self.expert_first_return
        )
    }
}

/// `tsl coachgan --student NAME`.
pub fn coachgan(ctx: &Context, name: &str) -> Result<CoachGanStudentRecord> {
    let cfg = ctx.settings();
    let c = config(ctx)?;
    let robot = cfg.student_robot(name)?;
    let device = ctx.device()?;
    let data = isv_file(ctx, c)?;
    let (teacher_gen, critic, teacher) = teacher_pair(ctx, c, &data)?;

    let start = Instant::now();
    let seed = ctx.seed_for(&format!("coachgan student {name}"));
    let (generator, history) = train_student_generator(
        &robot.arm.chain,
        &critic,
        &teacher.scale,
        c,
        &device.clone().autodiff(),
        seed,
        &mut ctx.bars.clone(),
    )?;
    let generator = generator.valid();
    let transfer_seconds = seconds(start);
    let links = robot.arm.chain.links();
    let path = ctx.dir.coachgan(&format!("students/{name}/generator.json"));
    save_checkpoint(&generator, &path, meta(ctx, name, links, &generator, "coachgan student generator"))?;

    let length: f64 = cfg.teacher.links.iter().sum();
    device.seed(ctx.seed_for(&format!("coachgan random init {name}")));
    let random = Decoder::new(&generator_shape(c, robot.arm.dof()), &device);
    let student_p = proposer(&generator, &critic, &robot.arm.chain, teacher.scale, c);
    let random_p = proposer(&random, &critic, &robot.arm.chain, teacher.scale, c);
    let teacher_p = proposer(&teacher_gen, &critic, &cfg.teacher_chain()?, teacher.scale, c);
    let error_seed = ctx.seed_for("coachgan proposals");
    let error = |p: &Proposer| proposal_error(p, &data.heldout, c.proposals, length, error_seed);

    let serve_seed = ctx.seed_for("coachgan serves");
    let max_steps = cfg.tennis.max_steps;
    let intercepted = |p: &Proposer, teacher_arm: bool| -> Result<f64> {
        let mut env = if teacher_arm {
            cfg.teacher_env(c.serves, max_steps)?
        } else {
            cfg.student_env(name, c.serves, max_steps)?.0
        };
        Ok(share(intercept(&mut env, p, c.line_x, c.proposals, serve_seed).iter().map(|r| r.returned)))
    };
    let (expert, _) = load_expert(ctx)?;
    let mut env = cfg.teacher_env(c.serves, max_steps)?;
    let expert_first_return =
        share(play_games(&mut env, serve_seed, &[], |obs| expert.act(obs)).scores.iter().map(|s| s.bounces > 0));
    let record = CoachGanStudentRecord {
        student: name.to_string(),
        seconds: transfer_seconds,
        generator_loss: losses(&history, GENERATOR_LOSS),
        heldout_contacts: data.heldout.len(),
        proposals: c.proposals,
        proposal_error: error(&student_p)?,
        random_init_proposal_error: error(&random_p)?,
        teacher_proposal_error: error(&teacher_p)?,
        serves: c.serves,
        interception: intercepted(&student_p, false)?,
        random_init_interception: intercepted(&random_p, false)?,
        teacher_interception: intercepted(&teacher_p, true)?,
        tsl_first_return: tsl_first_return(ctx, name, c.serves, serve_seed)?,
        expert_first_return,
    };
    critic_figure(ctx, &student_p, &data.heldout, c.proposals, name)?;
    ctx.save_record(&format!("coachgan_{name}"), &record)?;
    Ok(record)
}

/// The TSL student of each teacher kind with the `const` player on the interception serves:
/// the share of first returns. The player's knowledge of the agent (its z curve) is the one
/// `tsl eval` measured; without that record there is nothing to compare yet.
fn tsl_first_return(
    ctx: &Context,
    name: &str,
    serves: usize,
    seed: u64,
) -> Result<std::collections::BTreeMap<String, f64>> {
    let cfg = ctx.settings();
    let mut out = std::collections::BTreeMap::new();
    let Ok(record) = ctx.load_record::<TennisEvalRecord>("eval_tennis", "eval") else {
        return Ok(out);
    };
    for kind in cfg.teachers.keys() {
        let Some(games) = record.agents.get(&student_name(kind, name)) else { continue };
        if !ctx.dir.tennis_student(kind, name).exists() {
            continue;
        }
        let agent = load_student_agent(ctx, kind, name)?;
        let mut env = cfg.student_env(name, serves, cfg.tennis.max_steps)?.0;
        let curve = ZCurve { points: games.z_sweep.clone() };
        let mut player = Player::new(PlayerConfig::Const, curve, &env, ctx.seed_for("coachgan const"));
        let played = play_assisted(&mut env, &agent, &mut player, seed, &[]);
        out.insert(kind.clone(), share(played.scores.iter().map(|s| s.bounces > 0)));
    }
    Ok(out)
}

/// Fig. 2: the critic's score over bat-tip positions for the first held-out ball, the student's
/// proposals and its best one drawn as an arm.
fn critic_figure(ctx: &Context, p: &Proposer, heldout: &[IsvSample], k: usize, name: &str) -> Result<()> {
    let sample = heldout[0];
    let reach = p.chain.total_length() * 1.05;
    let (cols, rows) = (60, 60);
    let (x, y) = ([-reach, reach], [-reach, reach]);
    let values = (0..rows)
        .flat_map(|r| (0..cols).map(move |col| (r, col)))
        .map(|(r, col)| {
            let tip = [
                x[0] + (col as f64 + 0.5) * (x[1] - x[0]) / cols as f64,
                y[0] + (r as f64 + 0.5) * (y[1] - y[0]) / rows as f64,
            ];
            p.score(tip, &sample.ball)
        })
        .collect();
    let proposal = p.propose(&sample.ball, k, &mut Rng::seed_from(ctx.seed_for("coachgan figure")));
    let overlays = [
        Overlay { name: format!("{k} proposals"), points: proposal.tips.clone(), polyline: false },
        Overlay { name: format!("best ({name})"), points: p.chain.joint_positions(&proposal.q), polyline: true },
        Overlay { name: "expert's contact".into(), points: vec![sample.tip], polyline: false },
        Overlay { name: "ball at the line".into(), points: vec![[sample.ball[0], sample.ball[1]]], polyline: false },
    ];
    let svg = heat_map(
        &format!("CoachGAN critic over bat-tip positions ({name})"),
        "x (m)",
        "y (m)",
        &HeatGrid { x, y, cols, rows, values },
        &overlays,
    )?;
    tsl_artifacts::write_atomic(&ctx.dir.plot(&format!("coachgan_critic_{name}")), svg.as_bytes())?;
    Ok(())
}
