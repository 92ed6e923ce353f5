//! What a Tennis run shows, in one place: its figures (Fig. 12, Fig. 13, impact height against z,
//! noise tolerance) and its `report.html`, with the expert's figures of Fig. 11 when `eval
//! --expert` wrote them; `summary.json` ([`summary`]), the boost rows and curves ([`boost`]) and a
//! drawn game ([`drawing`]).

pub mod boost;
pub mod drawing;
pub mod summary;

use std::collections::BTreeMap;

use anyhow::Result;
use tsl_pipeline::{Figure, FigureWriter};
use tsl_report::{
    Band, BoxGroup, HistogramSeries, Report, Series, curves_with_bands, grouped_box_plot, histogram, line_chart,
    quantile,
};

use crate::records::{Context, RANDOM_INIT, TennisEvalRecord, TennisTeacherRecord, agent_name};
use summary::{StudentRow, TennisSummary};

/// A curve of `ys` against 1, 2, ... (epochs or steps).
pub(crate) fn epochs(name: &str, ys: &[f64]) -> Series {
    Series { name: name.to_string(), points: ys.iter().enumerate().map(|(i, y)| (i as f64 + 1.0, *y)).collect() }
}

fn as_f64(counts: &[usize]) -> Vec<f64> {
    counts.iter().map(|&c| c as f64).collect()
}

/// Writes every Tennis figure and returns them in report order.
fn write_figures(
    ctx: &Context,
    record: &TennisEvalRecord,
    teachers: &BTreeMap<String, TennisTeacherRecord>,
) -> Result<Vec<Figure>> {
    let mut out = FigureWriter::new(&ctx.dir);
    teacher_figures(&mut out, teachers)?;
    contacts_figure(&mut out, record)?;
    impact_figure(&mut out, record)?;
    noise_figure(&mut out, record, teachers)?;
    Ok(out.figures)
}

/// Fig. 12: each teacher's losses per epoch and the codes z of a batch.
fn teacher_figures(out: &mut FigureWriter, teachers: &BTreeMap<String, TennisTeacherRecord>) -> Result<()> {
    for (kind, t) in teachers {
        let curves = [epochs("reconstruction (Eq. 4)", &t.epochs.reconstruction), epochs("KL (Eq. 3)", &t.epochs.kl)];
        out.save(
            &format!("teacher_loss_{kind}"),
            line_chart(&format!("Tennis teacher `{kind}`: losses per epoch"), "epoch", "loss", &curves, true)?,
            format!("Fig. 12 (left), teacher `{kind}` ({:?} latent): reconstruction and KL loss per epoch.", t.latent),
        )?;
        let z: Vec<f64> = t.latent_batch.iter().map(|&v| f64::from(v)).collect();
        let what = match t.aim_scale {
            Some(s) => format!("its code is the shot's impact height, z = (h - {:.3}) / {:.3} m", s.mean, s.std),
            None => "the encoder's means".to_string(),
        };
        out.save(
            &format!("teacher_latent_{kind}"),
            histogram(
                &format!("Tennis teacher `{kind}`: z of a batch"),
                "z",
                &[HistogramSeries { name: format!("z ({} rows)", z.len()), values: z.clone() }],
                40,
                &[],
            )?,
            format!("Fig. 12 (right), teacher `{kind}`: the code z of {} random rows ({what}).", z.len()),
        )?;
    }
    Ok(())
}

/// Fig. 13: contacts per game, one group per player, one box per agent.
fn contacts_figure(out: &mut FigureWriter, record: &TennisEvalRecord) -> Result<()> {
    let mut groups: Vec<BoxGroup> = record
        .players
        .iter()
        .map(|player| BoxGroup {
            label: player.clone(),
            series: record
                .agents
                .iter()
                .filter_map(|(agent, g)| Some((agent.clone(), as_f64(g.bounces.get(player)?))))
                .collect(),
        })
        .collect();
    groups.push(BoxGroup {
        label: "PPO expert (sees P_wall)".into(),
        series: vec![("expert".into(), as_f64(&record.expert_bounces))],
    });
    out.save(
        "assist_bounces",
        grouped_box_plot("Wall contacts per 30 s game", "contacts per game", &groups)?,
        format!(
            "Fig. 13: wall contacts per whole 30 s game, {} seeded games per box of a scripted player or a hand \
             (`sweep`, `jumps`, `hold`, `hands`: z moved as people move it, whatever the target; the same \
             serves for every agent and player); `person NAME` groups are games people played with `tsl play`, \
             one at a time from the play seed's serves; box p25-p75 with the median, whiskers p10-p90, the mean \
             as a marker.",
            record.expert_bounces.len()
        ),
    )?;
    Ok(())
}

/// The impact height against a z held for the whole game, per agent.
fn impact_figure(out: &mut FigureWriter, record: &TennisEvalRecord) -> Result<()> {
    let bands: Vec<Band> = record
        .agents
        .iter()
        .map(|(agent, g)| Band {
            name: agent.clone(),
            points: g
                .z_sweep
                .iter()
                .map(|p| {
                    let mut h = p.impacts.clone();
                    h.sort_by(f64::total_cmp);
                    let m = tsl_report::mean(&h);
                    (p.z, m, quantile(&h, 0.25), quantile(&h, 0.75))
                })
                .collect(),
        })
        .collect();
    out.save(
        "assist_impact_vs_z",
        curves_with_bands("Impact height against z", "z (held for the whole game)", "impact height (m)", &bands)?,
        format!(
            "Mean wall impact height (band: p25-p75) of {} whole games at each z of the grid, z held constant.",
            record.agents.values().next().and_then(|g| g.z_sweep.first()).map_or(0, |p| p.bounces.len())
        ),
    )?;
    Ok(())
}

/// The teachers' contacts under actuator noise, when more than one level was played.
fn noise_figure(
    out: &mut FigureWriter,
    record: &TennisEvalRecord,
    teachers: &BTreeMap<String, TennisTeacherRecord>,
) -> Result<()> {
    let noise: Vec<Series> = teachers
        .keys()
        .filter_map(|kind| {
            let g = record.agents.get(&agent_name(kind))?;
            Some(Series {
                name: agent_name(kind),
                points: g.noise.iter().map(|n| (n.tip_noise_cm, n.mean_bounces)).collect(),
            })
        })
        .collect();
    if noise.iter().any(|s| s.points.len() > 1) {
        out.save(
            "assist_noise",
            line_chart(
                "Contacts under actuator noise (`const` player)",
                "bat-tip noise per step (cm)",
                "contacts per game",
                &noise,
                false,
            )?,
            "Mean wall contacts per game of the `const` player when every joint speed gets Gaussian noise; x is \
             the mean bat-tip displacement per step that the noise caused."
                .into(),
        )?;
    }
    Ok(())
}

/// Writes the figures and `report.html` of a Tennis run.
pub fn write(
    ctx: &Context,
    summary: &TennisSummary,
    record: &TennisEvalRecord,
    teachers: &BTreeMap<String, TennisTeacherRecord>,
) -> Result<()> {
    let figures = write_figures(ctx, record, teachers)?;
    let mut page = Report::new("tsl run: Tennis task, 4R teacher");
    // Fig. 13, the assistive games, opens the page when no session was recorded.
    let lead = figures.iter().find(|f| f.path.contains("assist_bounces")).or(figures.first());
    page.opening(&ctx.dir.films(), lead.map(|f| (f.path.as_str(), f.caption.as_str())));
    intro(&mut page, ctx, summary);
    let players: Vec<&str> = record.players.iter().map(String::as_str).collect();
    contacts_table(&mut page, summary, &players);
    student_table(&mut page, summary, &players);
    coachgan_table(&mut page, summary);
    let boost_figures = boost::write_figures(ctx, &boost::records(ctx)?)?;
    boost::section(&mut page, &summary.boost, &boost_figures);
    z_table(&mut page, summary);
    figure_list(&mut page, ctx, summary, &figures);
    page.json("summary.json", &serde_json::to_value(summary)?);
    tsl_artifacts::write_atomic(&ctx.dir.report(), page.render().as_bytes())?;
    Ok(())
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".to_string(), |v| format!("{v:.digits$}"))
}

/// What ran, and each stage's time.
fn intro(page: &mut Report, ctx: &Context, summary: &TennisSummary) {
    page.paragraph(&format!(
        "Config {} (hash {}), device {}, seed {}. A PPO expert learned the Tennis task with the 4R arm; each \
         teacher VAE learned its balanced shots; scripted players steer each teacher's decoder with a 1-D z \
         in {} seeded whole games of 30 s.",
        ctx.config.path.display(),
        ctx.config.hash,
        summary.device,
        summary.seed,
        summary.games
    ));
    let t = &summary.timings_s;
    let mut times = vec![
        vec!["expert training (PPO)".into(), format!("{:.1}", t.expert_training)],
        vec!["datasets".into(), format!("{:.1}", t.dataset)],
    ];
    times.extend(t.teacher.iter().map(|(k, s)| vec![format!("teacher {k}"), format!("{s:.1}")]));
    times.push(vec!["eval".into(), format!("{:.1}", t.eval)]);
    page.heading("Timings (s)").table(&["stage", "seconds"], &times);
}

/// Fig. 13's numbers: each teacher's (and the random decoder's) mean contacts per player, and the
/// expert's.
fn contacts_table(page: &mut Report, summary: &TennisSummary, players: &[&str]) {
    let mut header = vec!["agent"];
    header.extend(players);
    let mut rows = Vec::new();
    for (kind, row) in &summary.teachers {
        let mut r = vec![agent_name(kind)];
        r.extend(players.iter().map(|p| row.mean_bounces.get(*p).map_or("-".into(), |m| format!("{m:.1}"))));
        rows.push(r);
    }
    if let Some(row) = summary.teachers.values().next() {
        let mut r = vec![RANDOM_INIT.to_string()];
        r.extend(
            players.iter().map(|p| row.random_init_mean_bounces.get(*p).map_or("-".into(), |m| format!("{m:.1}"))),
        );
        rows.push(r);
    }
    page.heading("Wall contacts per 30 s game (mean)").table(&header, &rows);
    page.paragraph(&format!(
        "The PPO expert, given the target P_wall, on the same serves: {:.1}.",
        summary.expert.mean_bounces
    ));
}

/// Each student's contacts and retention per player (two tables, so that seven players and more
/// fit the page), then its bat-point gap and unreachable pairs.
fn student_table(page: &mut Report, summary: &TennisSummary, players: &[&str]) {
    let students: Vec<(String, &StudentRow)> = summary
        .teachers
        .iter()
        .flat_map(|(kind, row)| row.students.iter().map(move |(name, st)| (format!("student {kind}/{name}"), st)))
        .collect();
    if students.is_empty() {
        return;
    }
    let mut header = vec!["student"];
    header.extend(players);
    let per_player = |value: &dyn Fn(&StudentRow, &str) -> String| -> Vec<Vec<String>> {
        students
            .iter()
            .map(|(label, st)| std::iter::once(label.clone()).chain(players.iter().map(|p| value(st, p))).collect())
            .collect()
    };
    let contacts = per_player(&|st, p| st.mean_bounces.get(p).map_or("-".into(), |m| format!("{m:.2}")));
    page.heading("The TSL students (Eq. 13)");
    page.paragraph("Wall contacts per 30 s game (mean), by player:").table(&header, &contacts);
    let retention = per_player(&|st, p| opt(st.retention.get(p).copied().flatten(), 3));
    page.paragraph("Retention (the student's contacts over its teacher's), by player:").table(&header, &retention);
    let rows: Vec<Vec<String>> = students
        .iter()
        .map(|(label, st)| vec![label.clone(), opt(st.tip_distance.after_10, 3), format!("{}", st.unreachable_pairs)])
        .collect();
    page.table(&["student", "bat points after 10 steps / L", "unreachable pairs"], &rows);
}

/// What z does to each teacher.
fn z_table(page: &mut Report, summary: &TennisSummary) {
    let z_rows: Vec<Vec<String>> = summary
        .teachers
        .iter()
        .map(|(kind, r)| {
            vec![
                agent_name(kind),
                opt(r.z_impact_spearman, 3),
                opt(r.z_impact_range_m, 3),
                format!("{:.4}", r.final_reconstruction_loss),
                format!("{:.3}", r.final_kl),
            ]
        })
        .collect();
    page.heading("What z does")
        .table(&["teacher", "Spearman(z, impact)", "impact range (m)", "reconstruction", "KL"], &z_rows);
}

/// Every figure of the run in report order, with CoachGAN's and the expert's where they exist.
fn figure_list(page: &mut Report, ctx: &Context, summary: &TennisSummary, figures: &[Figure]) {
    page.heading("Figures");
    for f in figures {
        page.figure(&f.path, &f.caption);
    }
    for name in summary.coachgan.keys() {
        let plot = format!("coachgan_critic_{name}");
        if ctx.dir.plot(&plot).exists() {
            page.figure(
                &format!("plots/{plot}.svg"),
                &format!(
                    "As the paper's Fig. 2: the CoachGAN critic's score (dark: the expert's, relative to the map's \
                     highest) over bat-tip positions for one held-out ball, the {name} student's proposals and the \
                     best one as an arm, and the expert's real contact."
                ),
            );
        }
    }
    if ctx.dir.plot("coachgan_teacher_loss").exists() {
        page.figure(
            "plots/coachgan_teacher_loss.svg",
            "CoachGAN's teacher pair: critic and generator losses per step.",
        );
    }
    for name in ["expert_return", "expert_impacts", "expert_game"] {
        if ctx.dir.plot(name).exists() {
            page.figure(&format!("plots/{name}.svg"), &format!("The PPO expert ({name}); see expert.json."));
        }
    }
}

/// CoachGAN beside the TSL on the same serves (`tsl coachgan`).
fn coachgan_table(page: &mut Report, summary: &TennisSummary) {
    // The teacher's, the expert's and the test sizes are the same in every student's row.
    let Some(first) = summary.coachgan.values().next() else { return };
    let mut rows = Vec::new();
    for (name, c) in &summary.coachgan {
        let f = |v: f64| format!("{v:.4}");
        rows.push(vec![
            format!("CoachGAN {name}"),
            format!("{:.1}", c.transfer_s),
            f(c.proposal_error_p50),
            f(c.proposal_error_p90),
            format!("{:.3} (interception)", c.interception),
        ]);
        rows.push(vec![
            format!("untrained {name} generator"),
            "-".into(),
            f(c.random_init_proposal_error_p50),
            "-".into(),
            format!("{:.3} (interception)", c.random_init_interception),
        ]);
        for (kind, share) in &c.tsl_first_return {
            let seconds = c.tsl_transfer_s.get(kind).map_or("-".into(), |s| format!("{s:.1}"));
            rows.push(vec![
                format!("TSL {kind}/{name}"),
                seconds,
                "-".into(),
                "-".into(),
                format!("{share:.3} (first return, `const` player)"),
            ]);
        }
    }
    rows.push(vec![
        "CoachGAN teacher (4R)".into(),
        "-".into(),
        format!("{:.4}", first.teacher_proposal_error_p50),
        "-".into(),
        format!("{:.3} (interception)", first.teacher_interception),
    ]);
    rows.push(vec![
        "PPO expert (sees P_wall)".into(),
        "-".into(),
        "-".into(),
        "-".into(),
        format!("{:.3} (first return)", first.expert_first_return),
    ]);
    page.heading("CoachGAN beside the TSL (the paper's Sect. 3)")
        .table(&["method", "transfer (s)", "proposal error / L p50", "p90", "ball back at the wall"], &rows);
    page.paragraph(&format!(
        "Proposal error: the best of {} proposals by the critic against the expert's real contact, over {} \
         held-out contacts. The last column is over the same {} serves for every row: for CoachGAN the arm \
         moves at its joint-speed limit to its proposal when the ball crosses the line and holds it there; for \
         the TSL students and the expert, whether the first ball came back.",
        first.proposals, first.heldout_contacts, first.serves
    ));
}
