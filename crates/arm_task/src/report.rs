//! `report.html` of an arm task: the run's header, its timings, one block per student (the
//! task's own), every figure, and `summary.json` at the end.

use anyhow::Result;
use serde::Serialize;
use tsl_pipeline::{Context, Figure, RunSettings};
use tsl_report::Report;

use crate::records::Summary;

/// Writes the run's report page. `about` follows the config, device and seed in the opening
/// paragraph; `student_block` draws one student's numbers.
pub fn write_page<C: RunSettings, T: Serialize, S: Serialize>(
    ctx: &Context<C>,
    summary: &Summary<T, S>,
    (teacher, about): (&str, &str),
    figures: &[Figure],
    mut student_block: impl FnMut(&mut Report, &str, &S),
) -> Result<()> {
    let mut page = Report::new(&format!("tsl run: {} task, teacher {teacher}", summary.task));
    page.opening(&ctx.dir.films(), figures.first().map(|f| (f.path.as_str(), f.caption.as_str())));
    page.paragraph(&format!(
        "Config {} (hash {}), device {}, seed {}. {about}",
        ctx.config.path.display(),
        ctx.config.hash,
        summary.device,
        summary.seed,
    ));
    page.heading("Timings (s)").table(&["stage", "seconds"], &summary.timings_s.rows());
    for (name, s) in &summary.students {
        student_block(&mut page, name, s);
    }
    page.heading("Figures");
    for f in figures {
        page.figure(&f.path, &f.caption);
    }
    page.json("summary.json", &serde_json::to_value(summary)?);
    tsl_artifacts::write_atomic(&ctx.dir.report(), page.render().as_bytes())?;
    Ok(())
}

/// The opening of a student's steering paragraph: `steps` actions of a z the hand moved (control
/// period `dt` s) over `paths` (a count and its noun), and the start of the clause on the
/// `in_region_share` of them whose teacher stayed in the region.
pub fn steering_opening(steps: usize, dt: f64, paths: (usize, &str), in_region_share: f64) -> String {
    format!(
        "Steering for {steps} actions ({:.1} s) with z moved every step by a simulated hand, over {} {}; {:.0} % of",
        steps as f64 * dt,
        paths.0,
        paths.1,
        100.0 * in_region_share
    )
}
