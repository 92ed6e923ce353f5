//! Finds a ready posture for an arm of a tabletop config: IK from a guess onto the region's
//! middle pose (pointing down at the held yaw), so that a new arm's `ready` can be written
//! into its table.
//!
//! `cargo run --release -p tsl-tabletop --example ready_posture -- CONFIG ARM [GUESS...]`
//! (ARM: `teacher` or a student's name; GUESS: joint values in rad, default the table's `ready`).

use std::path::Path;

use anyhow::{Context, Result, bail};
use tsl_pipeline::settings::{Loaded, RunSettings as _};
use tsl_tabletop::Config;
use tsl_tabletop::config::Arms;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [config, name, guess @ ..] = args.as_slice() else {
        bail!("usage: ready_posture CONFIG ARM [GUESS...]");
    };
    let loaded: Loaded<Config> = Loaded::load(Path::new(config))?;
    loaded.config.validate()?;
    let arms = Arms::load(&loaded.config, Path::new(config))?;
    let arm = if name == "teacher" { &arms.teacher } else { arms.student(name)? };
    let guess: Vec<f64> = if guess.is_empty() {
        arm.ready.clone()
    } else {
        guess.iter().map(|g| g.parse::<f64>().context("a guess is joint values in rad")).collect::<Result<_>>()?
    };
    let region = &loaded.config.region;
    let middle = 0.5 * (region.inner_radius + region.outer_radius);
    let angle = (0.5 * (region.angle_min_deg + region.angle_max_deg)).to_radians();
    let target = region.target([middle * angle.cos(), middle * angle.sin(), region.z()]);
    let placed = arm.place(&target, &guess);
    let reach = arm.reach();
    println!("arm {}: converged {}, reach {reach:.4} m", arm.name, placed.converged);
    let q: Vec<String> = placed.q.iter().map(|v| format!("{v:.4}")).collect();
    println!("ready = [{}]", q.join(", "));
    Ok(())
}
