//! The frame on a toy task: a 1-joint "arm" whose effector is its joint angle.

use tsl_assist::{LiveInput, LiveScene, Picture, Window};
use tsl_models::{DenseMlp, DeviceKind, Mlp, MlpShape};
use tsl_rng::Rng;

use super::{ArmAgent, ArmLive, LiveArmTask, TRACE_LEN};
use crate::settings::{ArmBody, ArmEffector};

#[derive(Debug, Clone)]
struct Line;

/// A 1-joint arm whose effector is its joint angle plus an offset, so two arms differ.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Offset(f64);

impl ArmBody for Offset {
    fn name(&self) -> &str {
        "offset"
    }
    fn dof(&self) -> usize {
        1
    }
    fn body(&self) -> Vec<f64> {
        vec![self.0]
    }
}

impl ArmEffector for Offset {
    type Target = f64;
    fn target(&self, q: &[f64]) -> f64 {
        q[0] + self.0
    }
    fn path_row(&self, q: &[f64], row: &mut Vec<f32>) {
        row.push(self.target(q) as f32);
    }
}

impl LiveArmTask for Line {
    type Arm = Offset;
    type Point = f64;
    const NAME: &'static str = "line";
    fn dt(&self) -> f64 {
        0.1
    }
    fn step(&self, _: &Offset, q: &mut [f64], action: &[f32]) {
        q[0] += 0.1 * f64::from(action[0]);
    }
    fn point(arm: &Offset, q: &[f64]) -> f64 {
        arm.target(q)
    }
    fn place(arm: &Offset, target: &f64) -> Result<Vec<f64>, String> {
        Ok(vec![target - arm.0])
    }
    fn start(&self, teacher: &Offset, active: Option<&Offset>, rng: &mut Rng) -> Result<(Vec<f64>, Vec<f64>), String> {
        let point = rng.uniform(-1.0, 1.0);
        Ok((vec![point - active.unwrap_or(teacher).0], vec![point - teacher.0]))
    }
    fn window(&self) -> Window {
        Window::Centred { centre: [0.0, 0.0], height: 2.0 }
    }
    fn picture(_: &ArmLive<Self>) -> Picture {
        Picture { title: String::new(), shapes: Vec::new(), keys: "" }
    }
    fn numbers(_: &ArmLive<Self>) -> Vec<String> {
        vec!["line".into()]
    }
}

fn agent(name: &str, offset: f64, latent: usize) -> ArmAgent<Line> {
    let device = DeviceKind::Ndarray.device().unwrap();
    let decoder = DenseMlp::from_mlp(&Mlp::new(&MlpShape::new(latent + 1, &[4], 1), &device));
    ArmAgent::new(name, Offset(offset), decoder).unwrap()
}

fn scene() -> ArmLive<Line> {
    ArmLive::new(Line, agent("teacher", 0.0, 1), vec![agent("student", 0.5, 1)], "student", true, 3).unwrap()
}

#[test]
fn starts_switches_and_resets_keep_both_effectors_on_one_point() {
    let mut live = scene();
    let (teacher, ghost_q) = live.ghost().unwrap();
    assert_eq!(Line::point(&teacher.arm, ghost_q), Line::point(&live.active().arm, live.q()), "one start point");
    for _ in 0..TRACE_LEN + 5 {
        live.apply(&LiveInput::Step { z: vec![0.2] }).unwrap();
    }
    assert_eq!(live.traces().0.len(), TRACE_LEN, "the trace keeps its last points");
    assert_eq!(*live.traces().0.last().unwrap(), live.q()[0] + 0.5);
    let here = Line::point(&live.active().arm, live.q());
    live.apply(&LiveInput::Switch { agent: "teacher".into() }).unwrap();
    assert_eq!((live.agent(), live.q()[0], live.traces().0.len()), ("teacher", here, 1), "handed over where it was");
    let before = live.q()[0];
    live.apply(&LiveInput::Reset).unwrap();
    assert_ne!(live.q()[0], before, "a reset draws the next start");
    assert!(live.apply(&LiveInput::Switch { agent: "nobody".into() }).is_err());
}

#[test]
fn the_scene_tags_its_state_counts_its_steps_and_refuses_a_mismatched_z() {
    let mut live: Box<dyn LiveScene> = Box::new(scene());
    let err = live.apply(&LiveInput::Step { z: vec![0.5, 0.5] }).unwrap_err();
    assert!(err.contains("z has 2 entries; this scene's decoders take 1"), "{err}");
    assert_eq!((live.steps(), live.next_agent().as_str()), (0, "teacher"), "a refused input moves nothing");
    live.apply(&LiveInput::Step { z: vec![1.0] }).unwrap();
    assert!(live.state_text().starts_with("{\"line\":{\"agent\":\"student\""), "{}", live.state_text());
    assert_eq!(live.numbers(&[1.0], None), ["step 1  0.1 s", "z +1.00", "line"]);
    let err =
        ArmLive::new(Line, agent("teacher", 0.0, 1), vec![agent("wide", 0.0, 2)], "teacher", false, 0).unwrap_err();
    assert!(err.contains("agent `wide` takes a 2-D z, the teacher a 1-D one"), "{err}");
}
