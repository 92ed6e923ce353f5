//! The run's figures, written as SVG under plots/: the teacher VAE's losses per epoch, and per
//! student its TSL curve, histograms of the fixed-z position and orientation errors against the
//! baselines, and the arms before and after in three orthographic views ([`views`]).

use std::collections::BTreeMap;

use anyhow::Result;
use tsl_pipeline::{Figure, FigureWriter};
use tsl_report::{HistogramSeries, Series, histogram, line_chart, percentiles, side_by_side};

use crate::arm::SpatialArm;
use crate::drift::DriftReport;
use crate::records::{Run, StudentEval, TransferRecord, VaeRecord};

mod views;
#[cfg(test)]
mod views_tests;
#[cfg(test)]
mod write_tests;

pub use views::{Bounds, Plot, Stick, View, ViewRow, layout, region_outline, row_plots, scale_for, views_svg};

/// Errors below this are drawn at it on the log axes (a zero has no logarithm).
const LOG_FLOOR: f64 = 1e-4;

fn curve(name: &str, ys: &[f64]) -> Series {
    Series { name: name.to_string(), points: ys.iter().enumerate().map(|(i, y)| (i as f64 + 1.0, *y)).collect() }
}

/// Writes every figure and returns them in report order.
pub fn write_all(
    run: &Run,
    teacher: &VaeRecord,
    transfers: &BTreeMap<String, TransferRecord>,
    evals: &[StudentEval],
) -> Result<Vec<Figure>> {
    let mut out = FigureWriter::new(&run.ctx.dir);
    teacher_losses(&mut out, teacher)?;
    let steps = run.ctx.settings().eval.steps;
    for e in evals {
        if let Some(t) = transfers.get(&e.name) {
            tsl_curve(&mut out, t)?;
        }
        error_histograms(&mut out, steps, e)?;
        arm_views(&mut out, run, e)?;
    }
    Ok(out.figures)
}

/// The teacher cVAE's reconstruction loss (Eq. 4) and KL (Eq. 3) per epoch.
fn teacher_losses(out: &mut FigureWriter, teacher: &VaeRecord) -> Result<()> {
    if teacher.epochs.reconstruction.is_empty() && teacher.epochs.kl.is_empty() {
        return Ok(());
    }
    let robot = &teacher.robot;
    let series =
        [curve("reconstruction (Eq. 4)", &teacher.epochs.reconstruction), curve("KL (Eq. 3)", &teacher.epochs.kl)];
    out.save(
        "teacher_loss",
        line_chart(&format!("Teacher VAE ({robot}) losses per epoch"), "epoch", "loss (log)", &series, true)?,
        format!(
            "The {robot} teacher cVAE's mean reconstruction loss (Eq. 4, squared error of the joint-speed action) and KL (Eq. 3) per epoch over the IK expert's data; log scale."
        ),
    )
}

/// The TSL loss per step, and beside it the mean position and orientation errors after the horizon.
fn tsl_curve(out: &mut FigureWriter, t: &TransferRecord) -> Result<()> {
    let name = &t.student;
    let mut panels = Vec::new();
    if !t.loss.is_empty() {
        let series = [curve("TSL loss (Eq. 12)", &t.loss)];
        panels.push(line_chart(&format!("TSL loss ({name})"), "optimiser step", "loss (log)", &series, true)?);
    }
    let errors: Vec<Series> =
        [("position (mm)", &t.task.position_mm), ("orientation (degrees)", &t.task.orientation_deg)]
            .into_iter()
            .filter(|(_, ys)| !ys.is_empty())
            .map(|(label, ys)| curve(label, ys))
            .collect();
    if !errors.is_empty() {
        let title = format!("Errors after the horizon ({name})");
        panels.push(line_chart(&title, "optimiser step", "mm, degrees (log)", &errors, true)?);
    }
    if panels.is_empty() {
        return Ok(());
    }
    let phase = match t.steering_phase {
        Some((steps, horizon)) => format!(
            "; steps after {} are the steering phase ({steps} steps, horizon {horizon}, z moved every step)",
            t.steps
        ),
        None => String::new(),
    };
    out.save(
        &format!("tsl_loss_{name}"),
        side_by_side(&panels)?,
        format!(
            "TSL transfer to {name}, per optimiser step: left, the loss (Eq. 12); right, the batch's mean position error (mm) and orientation error (degrees) between the teacher's and the student's grippers after the horizon of {} step(s){phase}; log scales.",
            t.horizon
        ),
    )
}

/// A quantity of a [`DriftReport`]: its name, unit, file stem and values in that unit.
struct Quantity {
    name: &'static str,
    unit: &'static str,
    file: &'static str,
    values: fn(&DriftReport) -> Vec<f64>,
}

const QUANTITIES: [Quantity; 2] = [
    Quantity {
        name: "position error",
        unit: "mm",
        file: "position",
        values: |r| r.position_m.iter().map(|m| m * 1000.0).collect(),
    },
    Quantity {
        name: "orientation error",
        unit: "degrees",
        file: "orientation",
        values: |r| r.orientation_rad.iter().map(|a| a.to_degrees()).collect(),
    },
];

/// Per quantity: the TSL student's errors with its percentiles (linear axis) beside the TSL
/// student, the random initialisation and the direct VAE on one log axis (they differ by
/// orders of magnitude, which a shared linear axis would squash into one bin).
fn error_histograms(out: &mut FigureWriter, steps: usize, e: &StudentEval) -> Result<()> {
    let name = &e.name;
    let decoders = [
        ("TSL", Some(&e.tsl.drift)),
        ("random init", Some(&e.random_init.drift)),
        ("direct VAE", e.direct.as_ref().map(|d| &d.drift)),
    ];
    for q in &QUANTITIES {
        let tsl = (q.values)(&e.tsl.drift);
        if tsl.is_empty() {
            continue;
        }
        let p = percentiles(&tsl)?;
        let markers = [("p50".to_string(), p.p50), ("p90".to_string(), p.p90), ("p99".to_string(), p.p99)];
        let x_label = format!("{} ({})", q.name, q.unit);
        let one = [HistogramSeries { name: format!("TSL student {name}"), values: tsl.clone() }];
        let left = histogram(&format!("{name}: TSL {}", q.name), &x_label, &one, 40, &markers)?;
        let mut all = Vec::new();
        for (label, report) in decoders {
            let Some(values) = report.map(q.values) else { continue };
            let median = percentiles(&values)?.p50;
            all.push(HistogramSeries {
                name: format!("{label} (p50 {} {})", tsl_report::frame::fmt_num(median), q.unit),
                values: values.iter().map(|v| v.max(LOG_FLOOR).log10()).collect(),
            });
        }
        let log_label = format!("log10 of the {} ({})", q.name, q.unit);
        let right = histogram(&format!("{name}: TSL against the baselines"), &log_label, &all, 40, &[])?;
        out.save(
            &format!("{}_error_{name}", q.file),
            side_by_side(&[left, right])?,
            format!(
                "{name}: {} ({}) between the teacher's and the student's grippers after {steps} actions of one z from coinciding starts, {} samples. Left: the TSL student, with its p50, p90 and p99. Right: log10 of the error (below {LOG_FLOOR} {} drawn at it) of the TSL student, a randomly initialised student and the direct VAE (the student's own VAE on its own IK data, whose z means something else).",
                q.name,
                q.unit,
                tsl.len(),
                q.unit
            ),
        )?;
    }
    Ok(())
}

/// The arm's joint origins and its tool point at `q` (world, m).
pub fn stick_points(arm: &SpatialArm, q: &[f64]) -> Result<Vec<[f64; 3]>> {
    let (frames, tool) = arm.chain.joint_frames(q)?;
    Ok(frames.iter().map(|f| f.position).chain([tool.position]).collect())
}

/// The first and last poses of one example's arm, and its tool path.
fn example_arm(arm: &SpatialArm, path: &[Vec<f64>], colour: usize, row: &mut ViewRow) -> Result<()> {
    for (q, before) in [(path.first(), true), (path.last(), false)] {
        if let Some(q) = q {
            row.sticks.push(Stick { points: stick_points(arm, q)?, colour, before });
        }
    }
    let tool: Vec<[f64; 3]> = path.iter().map(|q| arm.pose(q).position).collect();
    row.paths.push((tool, colour));
    Ok(())
}

/// The teacher and the TSL student on the kept examples of the fixed-z evaluation, before and
/// after, in the top, front and side views.
fn arm_views(out: &mut FigureWriter, run: &Run, e: &StudentEval) -> Result<()> {
    let (teacher, student) = (&run.arms.teacher, run.arms.student(&e.name)?);
    let examples = &e.tsl.drift.examples;
    let mut rows = Vec::new();
    for (i, x) in examples.iter().enumerate() {
        let code: Vec<String> = x.code.iter().map(|v| format!("{v:.2}")).collect();
        let mut row = ViewRow {
            title: format!(
                "example {}: z = ({}), {:.1} mm apart at the end",
                i + 1,
                code.join(", "),
                1000.0 * e.tsl.drift.position_m[i]
            ),
            ..ViewRow::default()
        };
        example_arm(teacher, &x.teacher, 0, &mut row)?;
        example_arm(student, &x.student, 1, &mut row)?;
        rows.push(row);
    }
    let steps = examples.first().map_or(0, |x| x.teacher.len().saturating_sub(1));
    let names = [(0, format!("teacher {}", teacher.name)), (1, format!("student {}", e.name))];
    let title = format!("Teacher {} and student {} after the same {steps} actions", teacher.name, e.name);
    let region = &run.ctx.settings().region;
    let Some(svg) = views_svg(&title, &rows, region, &names, &format!("after {steps} actions")) else {
        return Ok(());
    };
    out.save(
        &format!("arms_{}", e.name),
        svg,
        format!(
            "Teacher {} (blue) and TSL student {} (orange) on {} examples of the fixed-z evaluation: each arm as the line through its joint origins to the tool point, dashed at the coinciding start, solid after {steps} actions of the same z; thin lines are the tool paths. Orthographic views at one scale (m): top (x-y, with the region's arcs), front (x-z) and side (y-z), with the table (solid) and the gripper's height over the region (dotted).",
            teacher.name,
            e.name,
            rows.len()
        ),
    )
}
