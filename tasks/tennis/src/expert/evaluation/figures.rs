//! The Tennis expert's figures (the paper's Fig. 11 and a drawn game), written as SVG under plots/.

use crate::records::Context;
use anyhow::Result;
use tsl_kinematics::PlanarChain;
use tsl_pipeline::{Figure, FigureWriter};
use tsl_ppo::UpdateRecord;
use tsl_report::{Series, line_chart};

use super::{DrawnGame, ExpertReport};
use crate::impact_figure::{ImpactSet, impact_distribution};
use crate::report::drawing::{TennisDrawing, tennis_game};

/// Seconds of play the drawn game shows (a whole 30 s game is a tangle of parabolas).
const DRAWN_SECONDS: f64 = 4.0;

/// Writes the learning curve, the impact distribution per target and one drawn game.
pub fn write_expert_figures(
    ctx: &Context,
    report: &ExpertReport,
    game: &DrawnGame,
    history: &[UpdateRecord],
) -> Result<Vec<Figure>> {
    let cfg = ctx.settings();
    let mut out = FigureWriter::new(&ctx.dir);
    let mut save = |name: &str, svg: String, caption: String| out.save(name, svg, caption);

    let points = |f: fn(&UpdateRecord) -> Option<f64>| {
        history.iter().filter_map(|r| Some((r.env_steps as f64 / 1e6, f(r)?))).collect()
    };
    let curve = [Series { name: "mean training return (last 100 games)".into(), points: points(|r| r.mean_return) }];
    save(
        "expert_return",
        line_chart("PPO expert: mean return per update", "env steps (millions)", "return", &curve, false)?,
        format!(
            "Fig. 11 (left): mean return of the last 100 training games after each of {} updates \
             (training reward: the paper's plus the hit bonus, games cut at {} steps).",
            history.len(),
            cfg.expert_training.episode_steps
        ),
    )?;

    let sets: Vec<ImpactSet> =
        report.per_target.iter().map(|t| ImpactSet { target: t.target, impacts: t.shots.clone() }).collect();
    if sets.iter().all(|s| s.impacts.is_empty()) {
        // An expert that never reaches the wall (early in training) has no distribution to draw.
        ctx.bars.note("warning: the expert made no wall impact; plots/expert_impacts.svg is not drawn");
    } else {
        save(
            "expert_impacts",
            impact_distribution("Impact heights of the expert's shots per target", &sets)?,
            format!(
                "Fig. 11 (right): impact heights on the wall of {} shots (evenly spaced over all the games' \
                 impacts) aimed at each of {} targets; the dashed line is perfect aim.",
                sets.first().map_or(0, |s| s.impacts.len()),
                sets.len()
            ),
        )?;
    }

    let chain = PlanarChain::new(cfg.teacher.links.clone())?;
    let shown = ((DRAWN_SECONDS / cfg.tennis.dt) as usize).min(game.steps.len());
    let steps = &game.steps[..shown];
    // The arm at each bat contact, and at the end of the window.
    let mut poses: Vec<Vec<[f64; 2]>> =
        steps.iter().filter(|s| s.bat_contact).chain(steps.last()).map(|s| chain.joint_positions(&s.after.q)).collect();
    poses.dedup();
    let impacts: Vec<f64> = steps.iter().filter_map(|s| s.wall_contact).collect();
    let drawing = TennisDrawing {
        arm_poses: poses,
        ball_path: steps.iter().map(|s| s.after.ball).collect(),
        ball_radius: cfg.tennis.ball_radius,
        wall_x: cfg.tennis.wall_x,
        target: game.target,
        impacts: impacts.clone(),
        floor: Some(cfg.tennis.fail_height),
        window: None,
    };
    save(
        "expert_game",
        tennis_game(&format!("The expert's first {DRAWN_SECONDS} s of a game (target {:.2})", game.target), &drawing)?,
        format!(
            "One game of the expert: the ball's path over its first {DRAWN_SECONDS} s, the arm at each bat \
             contact (the last link is the bat), and {} wall impacts against the target at {:.2}.",
            impacts.len(),
            game.target
        ),
    )?;
    Ok(out.figures)
}
