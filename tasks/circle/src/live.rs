//! The Circle task live: a decoder D(z, q) moves a planar arm, q' = q + dt D(z, q), while a
//! person holds a 2-D z; the teacher can follow as a ghost from the same effector with the same z.
//! The frame (agents, ghost, switches, traces) is the arm tasks' [`ArmLive`]; this file gives
//! what is Circle's: the arm's step, its starts and its picture.

use tsl_arm_task::{ArmAgent, ArmLive, LiveArmTask};
use tsl_assist::{Colour, Picture, Shape, Window};
use tsl_envs::Arm;
use tsl_rng::Rng;

use crate::env::CircleTask;

/// A Circle decoder and the arm it moves.
pub type CircleAgent = ArmAgent<CircleTask>;
/// The Circle scene of `tsl play`.
pub type CircleLive = ArmLive<CircleTask>;
/// What a recording stores of the Circle scene after each input.
pub type CircleState = tsl_arm_task::ArmState;

impl LiveArmTask for CircleTask {
    type Arm = Arm;
    type Point = [f64; 2];
    const NAME: &'static str = "circle";

    fn dt(&self) -> f64 {
        self.dt
    }
    /// q' = q + dt D(z, q).
    fn step(&self, _arm: &Arm, q: &mut [f64], action: &[f32]) {
        for (q, a) in q.iter_mut().zip(action) {
            *q += self.dt * f64::from(*a);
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
        let q = self.sample_start(teacher, rng).map_err(|e| e.to_string())?;
        let point = teacher.chain.effector(&q);
        let reach = |arm: &Arm| arm.reach(point).map_err(|e| e.to_string());
        Ok((reach(active.unwrap_or(teacher))?, reach(teacher)?))
    }

    fn window(&self) -> Window {
        Window::Centred { centre: [0.45, 0.4], height: 1.25 }
    }

    /// The task region's outline, the teacher ghost and its trace (grey), the agent and its trace.
    fn picture(live: &CircleLive) -> Picture {
        let mut shapes = region_outline(live.region());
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
            Some(_) => format!(" Circle: {} (grey: the teacher on the same z) ", live.agent()),
            None => format!(" Circle: {} ", live.agent()),
        };
        Picture { title, shapes, keys: "arrows/WASD z" }
    }

    fn numbers(live: &CircleLive) -> Vec<String> {
        ghost_distance(live).map(|d| format!("to teacher {:.2} % L", 100.0 * d)).into_iter().collect()
    }
}

/// The region's two arcs and its two radial edges.
fn region_outline(r: &CircleTask) -> Vec<Shape> {
    let arc = |radius: f64| -> Vec<[f64; 2]> {
        (0..=48)
            .map(|i| {
                let a = r.angle_min + (r.angle_max - r.angle_min) * f64::from(i) / 48.0;
                [radius * a.cos(), radius * a.sin()]
            })
            .collect()
    };
    let mut shapes = Vec::new();
    for radius in [r.inner_radius, r.outer_radius] {
        shapes.push(Shape::Line { points: arc(radius), colour: Colour::Yellow });
    }
    for a in [r.angle_min, r.angle_max] {
        let (c, s) = (a.cos(), a.sin());
        let points = vec![[r.inner_radius * c, r.inner_radius * s], [r.outer_radius * c, r.outer_radius * s]];
        shapes.push(Shape::Line { points, colour: Colour::Yellow });
    }
    shapes
}

/// The base, every joint and the effector of the arm in control.
pub fn joints(live: &CircleLive) -> Vec<[f64; 2]> {
    live.active().arm.chain.joint_positions(live.q())
}

/// The distance between the two effectors / the teacher's length L, when the ghost is shown.
pub fn ghost_distance(live: &CircleLive) -> Option<f64> {
    let (teacher, q) = live.ghost()?;
    let (a, b) = (live.active().arm.chain.effector(live.q()), teacher.arm.chain.effector(q));
    Some((a[0] - b[0]).hypot(a[1] - b[1]) / teacher.arm.total_length())
}
