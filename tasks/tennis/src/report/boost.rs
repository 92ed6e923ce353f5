//! What `tsl eval` makes of the `tsl boost` records: the `boost` rows of the Tennis
//! `summary.json`, the learning-curve figures and the report's table.

use std::collections::BTreeMap;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use tsl_pipeline::FigureWriter;
use tsl_report::Report;
use tsl_report::{Band, curves_with_bands, side_by_side};

use crate::records::{BoostRecord, BoostRun, Context, CurvePoint};

/// One student's boost against scratch (`summary.json` `boost.NAME`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BoostRow {
    pub seeds: usize,
    /// Env steps every run had (null below: not reached within it).
    pub budget_env_steps: usize,
    pub steps_to_10: PerMode<Vec<Option<usize>>>,
    pub steps_to_expert: PerMode<Vec<Option<usize>>>,
    /// Median scratch steps / median boost steps to 10 contacts per game; null when a median did
    /// not get there.
    pub speedup_to_10: Option<f64>,
    /// When boost's median got there and scratch's did not: budget / boost's median.
    pub speedup_to_10_at_least: Option<f64>,
    /// Contacts per game at the first curve point (boost: the copied decoder, before PPO) and at
    /// the last, means over the seeds.
    pub initial_mean_bounces: PerMode<f64>,
    pub final_mean_bounces: PerMode<f64>,
    /// Training seconds of each run.
    pub train_s: PerMode<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PerMode<T> {
    pub boost: T,
    pub scratch: T,
}

impl<T> PerMode<T> {
    fn from(runs: &[BoostRun], f: impl Fn(&[&BoostRun]) -> T) -> Self {
        let of = |mode: &str| runs.iter().filter(|r| r.mode == mode).collect::<Vec<_>>();
        Self { boost: f(&of("boost")), scratch: f(&of("scratch")) }
    }
}

/// The median of runs' steps with "not reached" as beyond every number; None if it is not reached.
fn median_steps(steps: &[Option<usize>]) -> Option<f64> {
    let mut sorted: Vec<f64> = steps.iter().map(|s| s.map_or(f64::INFINITY, |v| v as f64)).collect();
    sorted.sort_by(f64::total_cmp);
    let m = tsl_report::median(&sorted);
    m.is_finite().then_some(m)
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    tsl_report::mean(&v)
}

pub(crate) fn row(record: &BoostRecord) -> BoostRow {
    let runs = &record.runs;
    let steps_to_10 = PerMode::from(runs, |r| r.iter().map(|x| x.steps_to_10).collect::<Vec<_>>());
    let (boost_median, scratch_median) = (median_steps(&steps_to_10.boost), median_steps(&steps_to_10.scratch));
    let point = |first: bool| {
        move |r: &[&BoostRun]| {
            mean(r.iter().filter_map(|x| if first { x.curve.first() } else { x.curve.last() }).map(|p| p.mean_bounces))
        }
    };
    BoostRow {
        seeds: steps_to_10.boost.len(),
        budget_env_steps: record.budget_env_steps,
        speedup_to_10: boost_median.zip(scratch_median).map(|(b, s)| s / b.max(1.0)),
        speedup_to_10_at_least: match (boost_median, scratch_median) {
            (Some(b), None) => Some(record.budget_env_steps as f64 / b.max(1.0)),
            _ => None,
        },
        steps_to_expert: PerMode::from(runs, |r| r.iter().map(|x| x.steps_to_expert).collect::<Vec<_>>()),
        steps_to_10,
        initial_mean_bounces: PerMode::from(runs, point(true)),
        final_mean_bounces: PerMode::from(runs, point(false)),
        train_s: PerMode::from(runs, |r| r.iter().map(|x| x.train_s).collect::<Vec<_>>()),
    }
}

/// What `tsl boost` says of a record of student `student`: a line per run and the speedup.
pub fn describe(r: &BoostRecord, student: &str) -> String {
    let mut lines: Vec<String> = r
        .runs
        .iter()
        .map(|run| {
            let at = |s: Option<usize>| s.map_or("not reached".to_string(), |s| format!("{s} env steps"));
            let last = run.curve.last().map_or(f64::NAN, |p| p.mean_bounces);
            format!(
                "boost {student} {} (seed {}): 10 contacts at {}, the expert's {:.1} at {}; {last:.2} contacts at the end, {:.1} s",
                run.mode,
                run.seed,
                at(run.steps_to_10),
                r.expert_mean_bounces,
                at(run.steps_to_expert),
                run.train_s
            )
        })
        .collect();
    let row = row(r);
    lines.push(match (row.speedup_to_10, row.speedup_to_10_at_least) {
        (Some(s), _) => format!("boost {student}: speedup to 10 contacts {s:.2}x"),
        (None, Some(s)) => {
            format!("boost {student}: speedup to 10 contacts more than {s:.2}x (scratch's median not reached)")
        }
        _ => format!("boost {student}: boost's median did not reach 10 contacts"),
    });
    lines.join("\n")
}

/// The records of every student that has one, by name.
pub(crate) fn records(ctx: &Context) -> Result<BTreeMap<String, BoostRecord>> {
    let mut out = BTreeMap::new();
    for name in ctx.settings().students.keys() {
        let stage = format!("boost_{name}");
        if ctx.dir.record(&stage).exists() {
            out.insert(name.clone(), ctx.load_record(&stage, "boost")?);
        }
    }
    Ok(out)
}

/// One band per student and mode: the median over seeds at each curve point, the band from the
/// lowest to the highest seed (the points of all seeds are at the same updates).
fn bands(records: &BTreeMap<String, BoostRecord>, value: fn(&CurvePoint) -> f64) -> Vec<Band> {
    let mut out = Vec::new();
    for (name, record) in records {
        for mode in ["boost", "scratch"] {
            let curves: Vec<&Vec<CurvePoint>> =
                record.runs.iter().filter(|r| r.mode == mode).map(|r| &r.curve).collect();
            let len = curves.iter().map(|c| c.len()).min().unwrap_or(0);
            let points = (0..len)
                .map(|i| {
                    let mut ys: Vec<f64> = curves.iter().map(|c| value(&c[i])).collect();
                    ys.sort_by(f64::total_cmp);
                    let x = tsl_report::median(&curves.iter().map(|c| c[i].env_steps as f64).collect::<Vec<_>>());
                    (x / 1e6, tsl_report::median(&ys), ys[0], ys[ys.len() - 1])
                })
                .collect();
            out.push(Band { name: format!("{name} {mode}"), points });
        }
    }
    out
}

/// `plots/boost_curves.svg` (contacts and reward, side by side), with its caption.
pub(crate) fn write_figures(ctx: &Context, records: &BTreeMap<String, BoostRecord>) -> Result<Vec<(String, String)>> {
    if records.is_empty() {
        return Ok(Vec::new());
    }
    let seeds = records.values().map(|r| r.runs.len() / 2).max().unwrap_or(0);
    let games = ctx.settings().boost.as_ref().map_or(0, |b| b.eval_games);
    let mut out = FigureWriter::new(&ctx.dir);
    let panel = |title: &str, y_label: &str, value: fn(&CurvePoint) -> f64| {
        curves_with_bands(title, "env steps (millions)", y_label, &bands(records, value))
    };
    let contacts =
        panel("Boost (PPO from the TSL student) against scratch", "wall contacts per 30 s game", |p| p.mean_bounces)?;
    let reward = panel("The paper's reward", "paper reward per game", |p| p.mean_reward)?;
    out.save(
        "boost_curves",
        side_by_side(&[contacts, reward])?,
        format!(
            "Boost against PPO from scratch: wall contacts per game (left) and the paper's reward per game (right) \
             against env steps; median of {seeds} seeds, band from the lowest to the highest; {games} whole 30 s \
             games on the same serves at each point, the policy's mean action."
        ),
    )?;
    Ok(out.figures.into_iter().map(|f| (f.path, f.caption)).collect())
}

/// The report's table: steps to 10 contacts and to the expert's per seed, and the end points.
pub(crate) fn section(page: &mut Report, rows: &BTreeMap<String, BoostRow>, figures: &[(String, String)]) {
    if rows.is_empty() {
        return;
    }
    let steps = |v: &[Option<usize>]| {
        v.iter()
            .map(|s| s.map_or("-".to_string(), |s| format!("{:.2}M", s as f64 / 1e6)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut table = Vec::new();
    for (name, r) in rows {
        for (mode, to_10, to_expert, initial, last) in [
            (
                "boost",
                &r.steps_to_10.boost,
                &r.steps_to_expert.boost,
                r.initial_mean_bounces.boost,
                r.final_mean_bounces.boost,
            ),
            (
                "scratch",
                &r.steps_to_10.scratch,
                &r.steps_to_expert.scratch,
                r.initial_mean_bounces.scratch,
                r.final_mean_bounces.scratch,
            ),
        ] {
            table.push(vec![
                format!("{name} {mode}"),
                steps(to_10),
                steps(to_expert),
                format!("{initial:.2}"),
                format!("{last:.2}"),
            ]);
        }
        let speedup = match (r.speedup_to_10, r.speedup_to_10_at_least) {
            (Some(s), _) => format!("{s:.1}x"),
            (None, Some(s)) => format!("more than {s:.1}x"),
            _ => "-".into(),
        };
        table.push(vec![format!("{name} speedup to 10"), speedup, String::new(), String::new(), String::new()]);
    }
    page.heading("Boost: PPO from the transferred students (beyond the paper)").table(
        &[
            "run",
            "env steps to 10 contacts (per seed)",
            "to the expert's contacts",
            "contacts at the start",
            "at the end",
        ],
        &table,
    );
    let budget = rows.values().next().map_or(0, |r| r.budget_env_steps);
    page.paragraph(&format!(
        "Each run had {:.2}M env steps; '-' means not reached within them. Boost starts PPO's actor as the TSL \
         student decoder with z from the aim teacher's mapping of the target; scratch is PPO on the same robot with \
         the same settings and seeds.",
        budget as f64 / 1e6
    ));
    for (path, caption) in figures {
        page.figure(path, caption);
    }
}
