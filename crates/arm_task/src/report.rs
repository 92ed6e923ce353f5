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
