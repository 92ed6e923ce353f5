//! The run's figures (the paper's Fig. 9 and 10 and the TSL curve), written as SVG under plots/.

use std::collections::BTreeMap;

use anyhow::Result;
use tsl_envs::Arm;
use tsl_pipeline::{Figure, FigureWriter};
use tsl_report::{
    ArmDrawing, ArmPanel, HistogramSeries, Series, arm_grid_with_arcs, bar_chart, histogram, line_chart, percentiles,
    scatter,
};

use crate::records::{Context, StudentEval, TransferRecord, VaeRecord};
use crate::region::PlanarRegion;
use crate::settings::PlanarSettings;

fn curve(name: &str, ys: &[f64]) -> Series {
    Series { name: name.to_string(), points: ys.iter().enumerate().map(|(i, y)| (i as f64 + 1.0, *y)).collect() }
}

/// Writes every figure and returns them in report order.
pub fn write_all<C: PlanarSettings>(
    ctx: &Context<C>,
    teacher: &VaeRecord,
    transfers: &BTreeMap<String, TransferRecord>,
    directs: &BTreeMap<String, VaeRecord>,
    evals: &[StudentEval],
) -> Result<Vec<Figure>> {
    let cfg = ctx.settings();
    let mut out = FigureWriter::new(&ctx.dir);
    teacher_figures(&mut out, cfg, teacher, directs)?;
    let teacher_arm = cfg.teacher_arm()?;
    for e in evals {
        student_figures(&mut out, cfg, &teacher_arm, transfers.get(&e.name), e)?;
    }
    Ok(out.figures)
}

/// Fig. 9: the VAEs' losses per epoch and the teacher's codes of a batch.
fn teacher_figures(
    out: &mut FigureWriter,
    cfg: &impl PlanarSettings,
    teacher: &VaeRecord,
    directs: &BTreeMap<String, VaeRecord>,
) -> Result<()> {
    let teacher_name = &cfg.teacher().robot;
    let mut losses = vec![
        curve(&format!("reconstruction ({teacher_name} teacher)"), &teacher.epochs.reconstruction),
        curve(&format!("KL ({teacher_name} teacher)"), &teacher.epochs.kl),
    ];
    for (name, d) in directs {
        losses.push(curve(&format!("reconstruction ({name} direct VAE)"), &d.epochs.reconstruction));
    }
    out.save(
        "teacher_loss",
        line_chart("VAE training losses per epoch", "epoch", "loss", &losses, true)?,
        "Fig. 9 (left): reconstruction loss (Eq. 4) and KL (Eq. 3) per epoch.".into(),
    )?;
    let points: Vec<(f64, f64)> =
        teacher.latent_means.iter().map(|z| (z[0] as f64, z.get(1).copied().unwrap_or(0.0) as f64)).collect();
    out.save(
        "teacher_latent",
        scatter("Code z of a batch (encoder means)", "z1", "z2", &points)?,
        format!("Fig. 9 (right): the code z of {} random expert samples.", points.len()),
    )?;
    Ok(())
}

/// One student's figures: its TSL curve, Fig. 10's distances and arms, the baselines, steering.
fn student_figures(
    out: &mut FigureWriter,
    cfg: &impl PlanarSettings,
    teacher_arm: &Arm,
    transfer: Option<&TransferRecord>,
    e: &StudentEval,
) -> Result<()> {
    let name = &e.name;
    if let Some(t) = transfer {
        let series = [
            curve("TSL loss (Eq. 12)", &t.loss),
            curve("mean effector distance after the horizon / L", &t.task.distance_ratio),
        ];
        out.save(
            &format!("tsl_loss_{name}"),
            line_chart(&format!("TSL transfer to {name}"), "step", "value", &series, true)?,
            format!("TSL loss per step of the {name} student (horizon {}).", t.horizon),
        )?;
    }
    let p = percentiles(&e.tsl.drift.distance_ratio)?;
    let markers = vec![("p50".to_string(), p.p50), ("p90".to_string(), p.p90), ("p99".to_string(), p.p99)];
    let series = [HistogramSeries { name: format!("TSL student {name}"), values: e.tsl.drift.distance_ratio.clone() }];
    out.save(
        &format!("distance_{name}"),
        histogram(
            &format!("Effector distance after {} actions ({name})", cfg.eval().steps),
            "distance / L",
            &series,
            40,
            &markers,
        )?,
        format!(
            "Fig. 10: distance between teacher and {name} effectors after {} actions with the same z, {} samples.",
            cfg.eval().steps,
            e.tsl.drift.distance_ratio.len()
        ),
    )?;
    let mut bars = Vec::new();
    for (label, report) in
        [("TSL", Some(&e.tsl)), ("random init", Some(&e.random_init)), ("direct VAE", e.direct.as_ref())]
    {
        if let Some(r) = report.map(|r| &r.drift) {
            let q = percentiles(&r.distance_ratio)?;
            bars.push((format!("{label} p50"), q.p50, None));
            bars.push((format!("{label} p99"), q.p99, None));
        }
    }
    out.save(
        &format!("baselines_{name}"),
        bar_chart(&format!("{name}: distance / L after {} actions", cfg.eval().steps), "distance / L", &bars)?,
        format!(
            "The {name} TSL student against a randomly initialised student and the robot's own directly trained VAE (whose code means something else)."
        ),
    )?;
    if let Some(steering) = crate::steering_summary::SteeringEvals::of(e) {
        let steps = steering.tsl.distance_ratio.len();
        out.save(
            &format!("steering_{name}"),
            crate::steering_summary::steering_chart(name, &steering, cfg.region().dt())?,
            format!(
                "Steering for seconds (beyond the paper): distance between teacher and {name} effectors while a simulated hand moves z every step, {steps} actions, in-region paths; TSL student against a random initialisation and the direct VAE."
            ),
        )?;
    }
    let student_arm = cfg.student_arm(name)?;
    out.save(
        &format!("arms_{name}"),
        arm_figure(cfg, teacher_arm, &student_arm, e)?,
        format!(
            "Fig. 10 (right): teacher and {name} configurations at the start (faded) and after {} actions, with effector paths.",
            cfg.eval().steps
        ),
    )?;
    Ok(())
}

fn arm_figure(cfg: &impl PlanarSettings, teacher: &Arm, student: &Arm, e: &StudentEval) -> Result<String> {
    let panels: Vec<ArmPanel> = e
        .tsl
        .drift
        .examples
        .iter()
        .zip(&e.tsl.drift.distance_ratio)
        .map(|(x, distance_ratio)| {
            let first_last = |arm: &Arm, path: &[Vec<f64>], colour| {
                [(path.first(), true), (path.last(), false)]
                    .into_iter()
                    .filter_map(|(q, faded)| {
                        q.map(|q| ArmDrawing { joints: arm.chain.joint_positions(q), colour, faded, label: None })
                    })
                    .collect::<Vec<_>>()
            };
            let mut arms = first_last(teacher, &x.teacher, 0);
            arms.extend(first_last(student, &x.student, 1));
            let path_of = |arm: &Arm, path: &[Vec<f64>]| path.iter().map(|q| arm.chain.effector(q)).collect::<Vec<_>>();
            ArmPanel {
                title: format!(
                    "z = ({}) d = {:.4} L",
                    x.code.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(", "),
                    distance_ratio
                ),
                arms,
                paths: vec![(path_of(teacher, &x.teacher), 0), (path_of(student, &x.student), 1)],
            }
        })
        .collect();
    let l = teacher.total_length();
    let arcs = cfg.region().arcs(l);
    let legend = [(0, format!("teacher {}", teacher.name)), (1, format!("student {}", student.name))];
    Ok(arm_grid_with_arcs(
        &format!("Teacher and {} student after the same commands", student.name),
        &panels,
        3,
        [-0.3 * l, 1.0 * l, -0.3 * l, 1.0 * l],
        &legend,
        &arcs,
    )?)
}
