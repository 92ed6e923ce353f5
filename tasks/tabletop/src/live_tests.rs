//! The tabletop scene live, on the shipped robot files: a step moves the arm by its decoder
//! through its limits, the ghost starts on the agent's gripper pose, the picture puts the arms in
//! the top and front views, and a recorded state reads back as the scene's own text.

use std::path::Path;

use tsl_assist::{LiveInput, LiveScene, RecordedTick, Shape, Tick};
use tsl_models::{Decoder, DenseMlp, DeviceKind, MlpShape};
use tsl_pipeline::settings::Loaded;
use tsl_transfer::JointStep;
use tsl_transfer::testing::device_rng;

use crate::config::{Arms, Config};
use crate::live::{TabletopAgent, TabletopLive, TabletopState, Views, ghost_distance, points, pose, shapes};

fn loaded() -> (Config, Arms) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/tabletop-small.toml");
    let config: Loaded<Config> = Loaded::load(&path).unwrap();
    let arms = Arms::load(&config.config, &path).unwrap();
    (config.config, arms)
}

fn decoder(input: usize, output: usize, seed: u64) -> DenseMlp {
    let device = DeviceKind::Ndarray.device().unwrap();
    let _rng = device_rng();
    device.seed(seed);
    DenseMlp::from_mlp(Decoder::new(&MlpShape::new(input, &[16], output), &device).mlp())
}

/// A scene of the Panda teacher and a UR5e student with random decoders, the UR5e in control.
/// `box_half` narrows the UR5e's position limits to its ready posture +- that (rad).
fn scene(ghost: bool, box_half: Option<f64>) -> TabletopLive {
    let (config, arms) = loaded();
    let teacher = TabletopAgent::new("teacher", arms.teacher.clone(), decoder(2 + 7, 7, 1)).unwrap();
    let mut ur5e = arms.student("ur5e").unwrap().clone();
    if let Some(h) = box_half {
        ur5e.motion.lower = ur5e.ready.iter().map(|r| r - h).collect();
        ur5e.motion.upper = ur5e.ready.iter().map(|r| r + h).collect();
    }
    let student = TabletopAgent::new("ur5e", ur5e, decoder(2 + 6, 6, 2)).unwrap();
    TabletopLive::new(config.region, teacher, vec![student], "ur5e", ghost, 7).unwrap()
}

fn step(z: &[f64]) -> LiveInput {
    LiveInput::Step { z: z.to_vec() }
}

#[test]
fn a_step_moves_the_student_by_its_decoder_within_its_limits() {
    let mut live = scene(false, None);
    let agent = live.active().clone();
    let z = [0.8, -1.5];
    for _ in 0..20 {
        let q = live.q().to_vec();
        // By hand: the decoder's action on (z, q), clamped to the velocity limits, then clipped.
        let input: Vec<f32> = z.iter().chain(&q).map(|&v| v as f32).collect();
        let action = agent.decoder.forward(&input);
        let mut expected = q.clone();
        agent.arm.motion.step(&mut expected, &action);
        live.apply(&step(&z)).unwrap();
        assert_eq!(live.q(), expected.as_slice());
        let m = &agent.arm.motion;
        for j in 0..q.len() {
            assert!((live.q()[j] - q[j]).abs() <= m.dt * m.speed[j] * (1.0 + 1e-12), "joint {j} too fast");
        }
    }
    assert_eq!(live.steps(), 20);
    assert_eq!(live.traces().0.len(), 21, "the start and one tool point per step");
    // Narrow position limits hold: a step never leaves them, however far the start lies outside.
    let mut boxed = scene(false, Some(0.02));
    let m = boxed.active().arm.motion.clone();
    for _ in 0..5 {
        boxed.apply(&step(&z)).unwrap();
        for (j, q) in boxed.q().iter().enumerate() {
            assert!((m.lower[j]..=m.upper[j]).contains(q), "joint {j} at {q} outside its box");
        }
    }
}

#[test]
fn the_ghost_starts_on_the_agents_gripper_and_a_switch_hands_over_the_pose() {
    let mut live = scene(true, None);
    let (d, a) = ghost_distance(&live).unwrap();
    assert!(d < 1e-5 && a < 1e-4, "both grippers start on one pose: {d} m, {a} rad");
    assert!(live.region().contains(pose(&live).position), "the start lies over the region");
    for _ in 0..10 {
        live.apply(&step(&[1.0, -0.5])).unwrap();
    }
    assert!(ghost_distance(&live).unwrap().0 > 1e-4, "two different decoders drift apart");
    let (ghost_trace, trace) = (live.traces().1.len(), live.traces().0.len());
    assert_eq!((trace, ghost_trace), (11, 11));
    let before = pose(&live).position;
    live.apply(&LiveInput::Switch { agent: "teacher".into() }).unwrap();
    assert_eq!(live.agent(), "teacher");
    let now = pose(&live).position;
    assert!((0..3).all(|i| (now[i] - before[i]).abs() < 1e-4), "{now:?} vs {before:?}");
    assert!(ghost_distance(&live).unwrap().0 < 1e-4);
    assert!(live.apply(&LiveInput::Switch { agent: "gen3".into() }).unwrap_err().contains("unknown agent `gen3`"));
    live.apply(&LiveInput::Reset).unwrap();
    assert_ne!(pose(&live).position, now, "a reset draws a new start");
    assert!(ghost_distance(&scene(false, None)).is_none());
}

#[test]
fn the_picture_shows_the_arms_from_above_and_from_the_front() {
    let live = scene(true, None);
    let v = Views::of(live.region());
    let r = live.region().clone();
    let p = [0.5, -0.2, 0.3];
    assert_eq!(v.top(p), [0.5, -0.2]);
    assert_eq!(v.front(p), [0.5 + 1.6 * r.outer_radius, 0.3 - r.table_z - 0.65 * r.outer_radius]);
    let shapes = shapes(&live);
    let lines: Vec<&Vec<[f64; 2]>> = shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Line { points, .. } => Some(points),
            _ => None,
        })
        .collect();
    // The region's border lies on its two arcs in the top view.
    let radii: Vec<f64> = lines[0].iter().map(|p| p[0].hypot(p[1])).collect();
    assert!(radii.iter().all(|d| (d - r.inner_radius).abs() < 1e-9 || (d - r.outer_radius).abs() < 1e-9));
    // The table in the front view, at the table's height.
    assert!(lines[1].iter().all(|p| (p[1] - v.front([0.0, 0.0, r.table_z])[1]).abs() < 1e-12));
    // The agent's arm, last drawn: the top view, then the front view; its last point is the tool.
    let tool = pose(&live).position;
    let n = lines.len();
    assert_eq!(*lines[n - 3].last().unwrap(), v.top(tool));
    assert_eq!(*lines[n - 1].last().unwrap(), v.front(tool));
    let points = points(&live.active().arm, live.q());
    assert_eq!(lines[n - 1].len(), points.len(), "one point per joint origin and the tool");
}

#[test]
fn a_recorded_state_reads_back_as_the_scenes_text_and_the_same_inputs_repeat_it() {
    let inputs = [
        step(&[0.3, 0.1]),
        LiveInput::Reset,
        step(&[-1.0, 2.0]),
        LiveInput::Switch { agent: "teacher".into() },
        step(&[0.5, 0.5]),
    ];
    let base = scene(true, None);
    let run = || (Box::new(base.clone()) as Box<dyn LiveScene>).states_after(&inputs).unwrap();
    let texts = run();
    assert_eq!(texts, run());
    // Written as a recording writes a tick, read back as a replay reads it.
    let state = serde_json::value::RawValue::from_string(texts[2].clone()).unwrap();
    let line = serde_json::to_string(&Tick { input: inputs[2].clone(), state }).unwrap();
    let tick: RecordedTick = serde_json::from_str(&line).unwrap();
    assert!(tick.matches(&texts[2]) && !tick.matches(&texts[1]));
    assert_eq!(tick.input, inputs[2]);
    let tagged: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&texts[2]).unwrap();
    let state: TabletopState = serde_json::from_value(tagged["tabletop"].clone()).unwrap();
    assert_eq!((state.agent.as_str(), state.q.len(), state.ghost_q.map(|g| g.len())), ("ur5e", 6, Some(7)));
}
