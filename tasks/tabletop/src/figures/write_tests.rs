//! The figures and the report of a run written from hand-made records: every figure is written
//! under plots/, and report.html holds the numbers and every figure with its caption.

use std::collections::BTreeMap;
use std::path::Path;

use tsl_arm_task::cases::CaseExample;
use tsl_models::EpochLosses;
use tsl_pipeline::settings::Loaded;

use crate::config::{Arms, Config};
use crate::drift::DriftReport;
use crate::records::{Context, DecoderEval, Run, StudentEval, TransferExtras, TransferRecord, VaeRecord};
use crate::summary::{PoseErrors, PoseStats, StudentSummary, Summary, TeacherSummary, Timings};

fn run(out: &Path) -> Run {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/tabletop-small.toml");
    let config: Loaded<Config> = Loaded::load(&path).unwrap();
    let arms = Arms::load(&config.config, &path).unwrap();
    Run { ctx: Context::new(config, Some(out), None, None), arms }
}

/// `n` errors spread over `scale` (m) and a hundredth of a radian, and one example from the
/// arms' ready postures moved a little.
fn drift(run: &Run, scale: f64, n: usize) -> DriftReport {
    let (t, s) = (&run.arms.teacher, run.arms.student("ur5e").unwrap());
    let nudged = |q: &[f64]| q.iter().map(|v| v + 0.1).collect::<Vec<f64>>();
    DriftReport {
        position_m: (0..n).map(|i| scale * (1.0 + i as f64) / n as f64).collect(),
        orientation_rad: (0..n).map(|i| 0.01 * (i as f64 / n as f64)).collect(),
        velocity_events: 0,
        position_events: 3,
        unreachable_starts: 1,
        still_position_m: (0..n).map(|i| 0.05 + scale * i as f64 / n as f64).collect(),
        still_orientation_rad: vec![0.02; n],
        examples: vec![CaseExample {
            teacher: vec![t.ready.clone(), nudged(&t.ready)],
            student: vec![s.ready.clone(), nudged(&s.ready)],
            code: vec![0.5, -1.0],
        }],
    }
}

/// A hand-made student evaluation, teacher record and transfer record for `run`.
fn records(run: &Run) -> (StudentEval, VaeRecord, BTreeMap<String, TransferRecord>) {
    let eval = StudentEval {
        name: "ur5e".into(),
        tsl: DecoderEval { drift: drift(run, 0.004, 200), steering: None },
        random_init: DecoderEval { drift: drift(run, 0.3, 200), steering: None },
        direct: Some(DecoderEval { drift: drift(run, 0.1, 200), steering: None }),
    };
    let epochs = EpochLosses { reconstruction: vec![0.5, 0.2, 0.1], kl: vec![0.01, 0.02, 0.03] };
    let teacher = VaeRecord {
        robot: "panda".into(),
        seconds: 1.0,
        expert_seconds: 0.0,
        final_reconstruction_loss: 0.1,
        final_kl: 0.03,
        epochs,
        latent_means: Vec::new(),
    };
    let transfer = TransferRecord {
        student: "ur5e".into(),
        seconds: 2.0,
        pool_seconds: 0.5,
        steps: 3,
        horizon: 1,
        steering_phase: None,
        final_loss: 0.01,
        loss: vec![1.0, 0.1, 0.01],
        task: TransferExtras {
            unreachable_pairs: 4,
            own_state_rounds: vec![],
            ready: vec![0.0; 6],
            found_ready: None,
            position_mm: vec![30.0, 5.0, 2.0],
            orientation_deg: vec![3.0, 1.0, 0.5],
        },
    };
    (eval, teacher, BTreeMap::from([("ur5e".to_string(), transfer)]))
}

/// The summary `eval` makes for `run`.
fn summary_of(run: &Run, eval: &StudentEval) -> Summary {
    let reach = run.arms.teacher.reach();
    let stats = |d: &DecoderEval| PoseStats::new(&d.drift, reach).unwrap();
    let student = StudentSummary {
        tsl: stats(&eval.tsl),
        random_init: stats(&eval.random_init),
        never_moving: PoseErrors::never_moving(&eval.tsl.drift, reach).unwrap(),
        direct_vae: eval.direct.as_ref().map(stats),
        steering: None,
        samples: 200,
        steps: 10,
        unreachable_pairs: 4,
    };
    Summary {
        task: "tabletop".into(),
        device: "ndarray".into(),
        seed: 0,
        timings_s: Timings { expert: 1.0, teacher: 2.0, transfer: BTreeMap::from([("ur5e".into(), 3.0)]), eval: 4.0 },
        teacher: TeacherSummary {
            robot: "panda".into(),
            reach_m: reach,
            final_reconstruction_loss: 0.1,
            final_kl: 0.03,
            expert_limit_events: 0,
        },
        students: BTreeMap::from([("ur5e".to_string(), student)]),
    }
}

#[test]
fn every_figure_is_written_and_the_report_shows_it_with_the_numbers() {
    let out = std::env::temp_dir().join(format!("tabletop-figures-{}", std::process::id()));
    let run = run(&out);
    let (eval, teacher, transfers) = records(&run);
    let figures = super::write_all(&run, &teacher, &transfers, std::slice::from_ref(&eval)).unwrap();
    let names: Vec<&str> = figures.iter().map(|f| f.path.as_str()).collect();
    assert_eq!(
        names,
        [
            "plots/teacher_loss.svg",
            "plots/tsl_loss_ur5e.svg",
            "plots/position_error_ur5e.svg",
            "plots/orientation_error_ur5e.svg",
            "plots/arms_ur5e.svg"
        ]
    );
    for f in &figures {
        assert!(std::fs::read_to_string(out.join(&f.path)).unwrap().starts_with("<svg"), "{}", f.path);
    }
    let summary = summary_of(&run, &eval);
    let reach = summary.teacher.reach_m;
    crate::report::write(&run, &summary, &figures).unwrap();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let p50 = format!("<td>{:.2}</td>", summary.students["ur5e"].tsl.position_mm.p50);
    for word in [
        "Student ur5e",
        "position mm p50",
        "position / reach p50",
        "orientation deg p50",
        "direct VAE (own latent space)",
        "3 (0 velocity, 3 position)",
        &p50,
        &format!("{reach:.4} m"),
        "transfer ur5e",
        "plots/arms_ur5e.svg",
        "plots/orientation_error_ur5e.svg",
    ] {
        assert!(html.contains(word), "{word:?} missing from the report");
    }
    std::fs::remove_dir_all(&out).unwrap();
}
