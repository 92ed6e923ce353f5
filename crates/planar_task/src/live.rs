//! A planar task live: a decoder D(z, q) moves a planar arm, q' = q + dt D(z, q), while a
//! person holds a 2-D z; the teacher can follow as a ghost from the same effector with the same z.
//! The frame (agents, ghost, switches, traces) is the arm tasks' [`ArmLive`]; this file gives
//! what is the planar tasks': the arm's step, its starts and its picture, around the region's
//! outline.

use tsl_arm_task::{ArmAgent, ArmLive, LiveArmTask};
use tsl_assist::{Colour, Picture, Shape, Window};
use tsl_envs::Arm;
use tsl_rng::Rng;

use crate::region::PlanarRegion;

/// A planar region as the live frame's task.
#[derive(Debug, Clone, PartialEq)]
pub struct Planar<R>(pub R);

/// A planar decoder and the arm it moves.
pub type PlanarAgent<R> = ArmAgent<Planar<R>>;
/// The planar scene of `tsl play`.
pub type PlanarLive<R> = ArmLive<Planar<R>>;
/// What a recording stores of a planar scene after each input.
pub type PlanarState = tsl_arm_task::ArmState;

impl<R: PlanarRegion> LiveArmTask for Planar<R> {
    type Arm = Arm;
    type Point = [f64; 2];
    const NAME: &'static str = R::NAME;

    fn dt(&self) -> f64 {
        self.0.dt()
    }
    /// q' = q + dt D(z, q).
    fn step(&self, _arm: &Arm, q: &mut [f64], action: &[f32]) {
        for (q, a) in q.iter_mut().zip(action) {
            *q += self.0.dt() * f64::from(*a);
        }
    }
    fn point(arm: &Arm, q: &[f64]) -> [f64; 2] {
        arm.chain.effector(q)
    }
    /// A switch hands over the effector point; the next arm reaches it with its posture term.
    fn place(arm: &Arm, point: &[f64; 2]) -> Result<Vec<f64>, String> {
        arm.reach(*point).map_err(|e| e.to_string())
    }
    /// The teacher's own start distribution; both arms then reach its effector point by IK.
    fn start(&self, teacher: &Arm, active: Option<&Arm>, rng: &mut Rng) -> Result<(Vec<f64>, Vec<f64>), String> {
        let q = self.0.sample_start(teacher, rng).map_err(|e| e.to_string())?;
        let point = teacher.chain.effector(&q);
        let reach = |arm: &Arm| arm.reach(point).map_err(|e| e.to_string());
        Ok((reach(active.unwrap_or(teacher))?, reach(teacher)?))
    }

    fn window(&self) -> Window {
        self.0.window()
    }

    /// The task region's outline, the teacher ghost and its trace (grey), the agent and its trace.
    fn picture(live: &PlanarLive<R>) -> Picture {
        let outline = live.region().0.outline().into_iter();
        let mut shapes: Vec<Shape> = outline.map(|points| Shape::Line { points, colour: Colour::Yellow }).collect();
        shapes.push(Shape::Layer);
        let (trace, ghost_trace) = live.traces();
        if let Some((teacher, q)) = live.ghost() {
            shapes.push(Shape::Line { points: ghost_trace.to_vec(), colour: Colour::DarkGray });
            Picture::arm(&mut shapes, &teacher.arm.chain.joint_positions(q), Colour::DarkGray, Colour::Gray);
            shapes.push(Shape::Layer);
        }
        shapes.push(Shape::Line { points: trace.to_vec(), colour: Colour::Magenta });
        Picture::arm(&mut shapes, &joints(live), Colour::Cyan, Colour::White);
        let title = match live.ghost() {
            Some(_) => format!(" {}: {} (grey: the teacher on the same z) ", R::TITLE, live.agent()),
            None => format!(" {}: {} ", R::TITLE, live.agent()),
        };
        Picture { title, shapes, keys: "arrows/WASD z" }
    }

    fn numbers(live: &PlanarLive<R>) -> Vec<String> {
        ghost_distance(live).map(|d| format!("to teacher {:.2} % L", 100.0 * d)).into_iter().collect()
    }
}

/// The base, every joint and the effector of the arm in control.
pub fn joints<R: PlanarRegion>(live: &PlanarLive<R>) -> Vec<[f64; 2]> {
    live.active().arm.chain.joint_positions(live.q())
}

/// The distance between the two effectors / the teacher's length L, when the ghost is shown.
pub fn ghost_distance<R: PlanarRegion>(live: &PlanarLive<R>) -> Option<f64> {
    let (teacher, q) = live.ghost()?;
    let (a, b) = (live.active().arm.chain.effector(live.q()), teacher.arm.chain.effector(q));
    Some((a[0] - b[0]).hypot(a[1] - b[1]) / teacher.arm.total_length())
}
