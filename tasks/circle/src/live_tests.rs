//! The Circle scene live: what a person's inputs do, and that the same inputs give the same states.

use tsl_assist::{LiveInput, LiveScene};
use tsl_envs::Arm;
use tsl_models::{DenseMlp, DeviceKind, Mlp, MlpShape};
use tsl_planar_task::Planar;
use tsl_planar_task::live::{ghost_distance, joints};

use crate::env::CircleTask;
use crate::{CircleAgent, CircleLive};

pub(crate) fn decoder(seed: u64, input: usize, output: usize) -> DenseMlp {
    let device = DeviceKind::Ndarray.device().unwrap();
    device.seed(seed);
    DenseMlp::from_mlp(&Mlp::new(&MlpShape::new(input, &[16], output), &device))
}

fn circle_agent(name: &str, links: Vec<f64>, seed: u64) -> CircleAgent {
    let n = links.len();
    let arm = Arm::new(name, links, None, 0.65, 1.0).unwrap();
    CircleAgent::new(name, arm, decoder(seed, 2 + n, n)).unwrap()
}

fn circle(ghost: bool) -> CircleLive {
    let teacher = circle_agent("teacher", vec![0.2; 5], 1);
    let student = circle_agent("4r", vec![0.25; 4], 2);
    CircleLive::new(Planar(CircleTask::paper()), teacher, vec![student], "4r", ghost, 7).unwrap()
}

fn step(z: &[f64]) -> LiveInput {
    LiveInput::Step { z: z.to_vec() }
}

#[test]
fn the_circle_ghost_starts_on_the_agents_effector_and_follows_the_same_z() {
    let mut scene = circle(true);
    assert!(ghost_distance(&scene).unwrap() < 1e-6, "both arms start on one effector point");
    let start = joints(&scene);
    for _ in 0..10 {
        scene.apply(&step(&[1.0, -0.5])).unwrap();
    }
    assert_ne!(joints(&scene), start, "z moves the arm");
    let (trace, ghost_trace) = scene.traces();
    assert_eq!((trace.len(), ghost_trace.len()), (11, 11));
    assert!(ghost_distance(&scene).unwrap() > 0.0, "two different decoders drift apart");
    // A switch hands the arm over where it is; the ghost is put back on it.
    let effector = *joints(&scene).last().unwrap();
    scene.apply(&LiveInput::Switch { agent: "teacher".into() }).unwrap();
    assert_eq!(scene.agent(), "teacher");
    let now = *joints(&scene).last().unwrap();
    assert!((now[0] - effector[0]).hypot(now[1] - effector[1]) < 1e-6);
    assert!(ghost_distance(&scene).unwrap() < 1e-6);
    assert!(scene.apply(&LiveInput::Switch { agent: "6r".into() }).unwrap_err().contains("unknown agent `6r`"));
    // A reset draws a new start from the session's seed.
    scene.apply(&LiveInput::Reset).unwrap();
    assert_ne!(*joints(&scene).last().unwrap(), now);
    assert!(ghost_distance(&circle(false)).is_none());
}

#[test]
fn the_same_inputs_give_the_same_states() {
    let inputs =
        [step(&[0.3, 0.1]), LiveInput::Reset, step(&[-1.0, 2.0]), LiveInput::Switch { agent: "teacher".into() }];
    // One set of decoders (the device's seed is shared by the tests running beside this one).
    let base = circle(true);
    let run = || (Box::new(base.clone()) as Box<dyn LiveScene>).states_after(&inputs).unwrap();
    assert_eq!(run(), run());
}
