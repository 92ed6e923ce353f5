//! `report.html`: every figure of the run and its numbers on one page.

use anyhow::Result;
use tsl_arm_task::report::{steering_opening, write_page};
use tsl_pipeline::Figure;
use tsl_report::{Percentiles, Report};

use crate::records::Context;
use crate::region::PlanarRegion;
use crate::settings::PlanarSettings;
use crate::summary::{StudentSummary, Summary};

fn row(label: &str, p: &Percentiles) -> Vec<String> {
    vec![
        label.to_string(),
        format!("{:.5}", p.p50),
        format!("{:.5}", p.p90),
        format!("{:.5}", p.p99),
        format!("{:.5}", p.max),
    ]
}

pub fn write<C: PlanarSettings>(ctx: &Context<C>, summary: &Summary, figures: &[Figure]) -> Result<()> {
    let cfg = ctx.settings();
    let about = format!(
        "A teacher VAE learned the IK expert of the {} arm; each student decoder learned from the frozen teacher decoder alone through the Task-Specific Loss.",
        cfg.teacher().robot
    );
    write_page(ctx, summary, (&cfg.teacher().robot, &about), figures, |page, name, s| {
        student_block(page, name, s, summary, cfg.region().dt())
    })
}

/// One student's drift, steering and direct-VAE numbers.
fn student_block(page: &mut Report, name: &str, s: &StudentSummary, summary: &Summary, dt: f64) {
    page.heading(&format!("Student {name}"));
    page.paragraph(&format!(
        "Effector distance after {} actions with the same z, / L, over {} samples (teacher mean travel {:.4} L). TSL horizon {}.",
        s.steps, s.samples, s.mean_travel_ratio, s.horizon
    ));
    let mut rows = vec![row("TSL student", &s.distance_ratio), row("random init", &s.random_init_distance_ratio)];
    if let Some(d) = &s.direct_vae_distance_ratio {
        rows.push(row("direct VAE (own latent space)", d));
    }
    page.table(&["decoder", "p50", "p90", "p99", "max"], &rows);
    if let Some(st) = &s.steering {
        page.paragraph(&format!(
            "{} the paths keep the teacher in the task region. Null-space share of the squared joint speed: teacher {:.3}, student {:.3}.",
            steering_opening(st.steps, dt, (st.samples, "samples"), st.in_region_share),
            st.null_space_share.teacher,
            st.null_space_share.student
        ));
        let mut rows = vec![row("TSL student, all paths", &st.distance_ratio_final)];
        if let Some(p) = &st.in_region_distance_ratio_final {
            rows.push(row("TSL student, in-region paths", p));
        }
        rows.push(row("random init, all paths", &st.random_init_distance_ratio_final));
        if let Some(d) = &st.direct_vae_distance_ratio_final {
            rows.push(row("direct VAE, all paths", d));
        }
        page.table(&["after the last action", "p50", "p90", "p99", "max"], &rows);
    }
    if let Some(secs) = s.direct_vae_train_s {
        page.paragraph(&format!(
            "Direct VAE route (own expert data + VAE training): {secs:.2} s; TSL transfer: {:.2} s.",
            summary.timings_s.transfer.get(name).copied().unwrap_or(f64::NAN)
        ));
    }
}
