//! `report.html`: every figure of the run and its numbers on one page.

use anyhow::Result;
use tsl_arm_task::report::{steering_opening, write_page};
use tsl_pipeline::Figure;
use tsl_report::{Percentiles, Report};

use crate::records::Run;
use crate::summary::{PoseStats, SteeringSummary, StudentSummary, Summary};

fn cells(p: &Percentiles, digits: usize) -> [String; 4] {
    [p.p50, p.p90, p.p99, p.max].map(|v| format!("{v:.digits$}"))
}

/// One decoder's position row: mm and / the teacher's reach (p50, p90, p99, max each).
fn position_row(label: &str, mm: &Percentiles, ratio: &Percentiles) -> Vec<String> {
    let mut row = vec![label.to_string()];
    row.extend(cells(mm, 2));
    row.extend(cells(ratio, 5));
    row
}

/// One decoder's orientation row (degrees), its limit violations and its missed starts.
fn orientation_row(label: &str, s: &PoseStats) -> Vec<String> {
    let mut row = vec![label.to_string()];
    row.extend(cells(&s.orientation_deg, 3));
    row.push(format!(
        "{} ({} velocity, {} position)",
        s.limit_violations, s.limit_events.velocity, s.limit_events.position
    ));
    row.push(s.unreachable_starts.to_string());
    row
}

const POSITION_HEADER: [&str; 9] =
    ["decoder", "position mm p50", "p90", "p99", "max", "position / reach p50", "p90", "p99", "max"];
const ORIENTATION_HEADER: [&str; 7] =
    ["decoder", "orientation deg p50", "p90", "p99", "max", "limit violations", "unreachable starts"];

fn ratio_row(label: &str, p: Option<&Percentiles>) -> Vec<String> {
    let mut row = vec![label.to_string()];
    match p {
        Some(p) => row.extend(cells(p, 5)),
        None => row.extend(["no in-region path".to_string(), String::new(), String::new(), String::new()]),
    }
    row
}

fn steering_block(page: &mut Report, st: &SteeringSummary, dt: f64) {
    page.paragraph(&format!(
        "{} them keep the teacher's gripper over the region throughout (the in-region paths). Limit events of the TSL student on the in-region paths: {} velocity, {} position ({:.3} % of their joint steps); on all paths {} ({:.3} %).",
        steering_opening(st.steps, dt, (st.samples, "paths"), st.in_region_share),
        st.limit_events.velocity,
        st.limit_events.position,
        100.0 * st.limit_event_share,
        st.limit_violations,
        100.0 * st.all_limit_event_share
    ));
    let mut rows = vec![
        ratio_row("TSL student, in-region paths", st.position_ratio_final.as_ref()),
        ratio_row("TSL student, all paths", Some(&st.all_position_ratio_final)),
        ratio_row("random init, in-region paths", st.random_init_position_ratio_final.as_ref()),
    ];
    if let Some(d) = &st.direct_vae_position_ratio_final {
        rows.push(ratio_row("direct VAE, in-region paths", Some(d)));
    }
    page.table(&["position / reach after the last action", "p50", "p90", "p99", "max"], &rows);
    if let Some(p) = &st.orientation_deg_final {
        let mut row = vec!["TSL student, in-region paths".to_string()];
        row.extend(cells(p, 3));
        page.table(&["orientation deg after the last action", "p50", "p90", "p99", "max"], &[row]);
    }
}

fn student_block(page: &mut Report, name: &str, s: &StudentSummary, dt: f64) {
    page.heading(&format!("Student {name}"));
    page.paragraph(&format!(
        "Errors between the teacher's and the student's grippers after {} actions of one z from coinciding starts, over {} samples: position in mm and as a share of the teacher's reach, orientation as the geodesic angle in degrees. Limit violations count the student's joint steps over all samples and actions whose command exceeded a velocity limit or that a position limit stopped. {} of the transfer's start pairs had a student IK that missed.",
        s.steps, s.samples, s.unreachable_pairs
    ));
    let mut decoders = vec![("TSL student", &s.tsl), ("random init", &s.random_init)];
    if let Some(d) = &s.direct_vae {
        decoders.push(("direct VAE (own latent space)", d));
    }
    let mut rows: Vec<_> =
        decoders.iter().map(|(label, p)| position_row(label, &p.position_mm, &p.position_ratio)).collect();
    rows.push(position_row("never moving", &s.never_moving.position_mm, &s.never_moving.position_ratio));
    page.table(&POSITION_HEADER, &rows);
    let rows: Vec<_> = decoders.iter().map(|(label, p)| orientation_row(label, p)).collect();
    page.table(&ORIENTATION_HEADER, &rows);
    if let Some(st) = &s.steering {
        steering_block(page, st, dt);
    }
}

pub fn write(run: &Run, summary: &Summary, figures: &[Figure]) -> Result<()> {
    let teacher = &summary.teacher;
    let about = format!(
        "A teacher VAE learned the IK expert of the {} arm ({} of the expert's steps met a limit); each student decoder learned from the frozen teacher decoder alone through the Task-Specific Loss, by the spatial FK. The teacher's reach, the unit of every ratio: {:.4} m. Final teacher losses: reconstruction {:.5}, KL {:.5}.",
        teacher.robot,
        teacher.expert_limit_events,
        teacher.reach_m,
        teacher.final_reconstruction_loss,
        teacher.final_kl
    );
    let dt = run.ctx.settings().region.dt;
    write_page(&run.ctx, summary, (&teacher.robot, &about), figures, |page, name, s| student_block(page, name, s, dt))
}
