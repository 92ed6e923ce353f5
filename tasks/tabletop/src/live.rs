//! The tabletop task live: a decoder D(z, q) moves a real arm within its limits,
//! q' = clip(q + dt v_max clamp(D(z, q), -1, 1)) (its [`ArmMotion`](crate::limits::ArmMotion)),
//! while a person holds a 2-D z; the teacher can follow as a ghost from the same gripper pose
//! with the same z. The frame (agents, ghost, switches, traces) is the arm tasks' [`ArmLive`];
//! this file gives what is the tabletop's: the arm's step, its starts, and the picture, which
//! shows the scene from above (x-y, with the region's arcs) and from the front (x-z, with the
//! table), side by side in one plane, and in 3-D for the web page.

use tsl_arm_task::{ArmAgent, ArmLive, LiveArmTask};
use tsl_assist::{Colour, Picture, Shape, Solid, SolidShape, Window};
use tsl_kinematics::Pose;
use tsl_rng::Rng;
use tsl_transfer::JointStep;

use crate::arm::SpatialArm;
use crate::expert::TableExpert;
use crate::pose_loss::geodesic_angle;
use crate::region::TableRegion;

/// Teacher starts drawn before giving up on one the agent in control reaches too.
const START_TRIES: usize = 20;

/// A tabletop decoder and the arm it moves.
pub type TabletopAgent = ArmAgent<TableRegion>;
/// The tabletop scene of `tsl play`.
pub type TabletopLive = ArmLive<TableRegion>;
/// What a recording stores of the tabletop scene after each input.
pub type TabletopState = tsl_arm_task::ArmState;

impl LiveArmTask for TableRegion {
    type Arm = SpatialArm;
    /// The tool point (world, m).
    type Point = [f64; 3];
    const NAME: &'static str = "tabletop";

    fn dt(&self) -> f64 {
        self.dt
    }
    /// The decoder's action through the arm's velocity clamp and position limits, as in
    /// training and evaluation.
    fn step(&self, arm: &SpatialArm, q: &mut [f64], action: &[f32]) {
        arm.motion.step(q, action);
    }
    fn point(arm: &SpatialArm, q: &[f64]) -> [f64; 3] {
        arm.pose(q).position
    }
    /// A switch hands over the gripper pose, placed as near it as the arm's IK goes from its
    /// ready posture (a pose one arm holds may lie beyond another's reach).
    fn place(arm: &SpatialArm, pose: &Pose) -> Result<Vec<f64>, String> {
        Ok(arm.place_near_ready(pose).q)
    }
    /// A start of the teacher (its IK expert's start distribution), the agent in control
    /// reaching the same gripper pose by IK from its ready posture; a start it misses is drawn
    /// again.
    fn start(
        &self,
        teacher: &SpatialArm,
        active: Option<&SpatialArm>,
        rng: &mut Rng,
    ) -> Result<(Vec<f64>, Vec<f64>), String> {
        for _ in 0..START_TRIES {
            let ghost_q = TableExpert::start(self, teacher, rng).map_err(|e| e.to_string())?;
            let Some(arm) = active else { return Ok((ghost_q.clone(), ghost_q)) };
            let placed = arm.place_near_ready(&teacher.pose(&ghost_q));
            if placed.converged {
                return Ok((placed.q, ghost_q));
            }
        }
        Err(format!("its IK missed {START_TRIES} teacher starts in a row"))
    }

    fn window(&self) -> Window {
        Views::of(self).window()
    }

    fn picture(live: &TabletopLive) -> Picture {
        let title = match live.ghost() {
            Some(_) => format!(" Tabletop: {} (grey: the teacher on the same z) ", live.agent()),
            None => format!(" Tabletop: {} ", live.agent()),
        };
        Picture { title, shapes: shapes(live), keys: "arrows/WASD z" }
    }

    fn solid(live: &TabletopLive) -> Option<Solid> {
        Some(solid(live))
    }

    fn numbers(live: &TabletopLive) -> Vec<String> {
        let region = live.region();
        let p = pose(live).position;
        let mut lines = vec![
            format!("gripper {:.0} mm over the table", 1000.0 * (p[2] - region.table_z)),
            if region.contains(p) { "over the region".into() } else { "off the region".into() },
        ];
        if let Some((d, a)) = ghost_distance(live) {
            lines.push(format!("to teacher {:.1} mm, {:.1} deg", 1000.0 * d, a.to_degrees()));
        }
        lines
    }
}

/// The arm's joint origins, then its tool point (world, m).
pub fn points(arm: &SpatialArm, q: &[f64]) -> Vec<[f64; 3]> {
    let (frames, tool) = arm.chain.joint_frames(q).expect("q has one value per joint");
    frames.iter().map(|f| f.position).chain([tool.position]).collect()
}

/// The gripper pose of the arm in control.
pub fn pose(live: &TabletopLive) -> Pose {
    live.active().arm.pose(live.q())
}

/// The position (m) and orientation (rad) distances between the two grippers, when the ghost
/// is shown.
pub fn ghost_distance(live: &TabletopLive) -> Option<(f64, f64)> {
    let (teacher, q) = live.ghost()?;
    let (a, b) = (pose(live), teacher.arm.pose(q));
    let d = (0..3).map(|i| (a.position[i] - b.position[i]).powi(2)).sum::<f64>().sqrt();
    Some((d, geodesic_angle(&a.rotation, &b.rotation)))
}

/// Where the two views lie in the picture's plane: the top view as it is (x right, y up), the
/// front view (x right, z up) to its right, both scaled with the region's outer radius R.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Views {
    /// The front view's x offset and the z that lands on the picture's y = 0.
    pub front_dx: f64,
    pub front_z0: f64,
    /// The horizontal extent of one view before its offset, and the picture's half height.
    pub x_range: [f64; 2],
    pub half_height: f64,
}

impl Views {
    pub fn of(region: &TableRegion) -> Self {
        let r = region.outer_radius;
        // The arms rise to about 1.4 R above the table; the band [-0.1 R, 1.4 R] is centred.
        Self {
            front_dx: 1.6 * r,
            front_z0: region.table_z + 0.65 * r,
            x_range: [-0.3 * r, 1.2 * r],
            half_height: 1.05 * r,
        }
    }

    pub fn top(&self, p: [f64; 3]) -> [f64; 2] {
        [p[0], p[1]]
    }

    pub fn front(&self, p: [f64; 3]) -> [f64; 2] {
        [p[0] + self.front_dx, p[2] - self.front_z0]
    }

    fn window(&self) -> Window {
        let centre = (self.x_range[0] + self.x_range[1] + self.front_dx) / 2.0;
        Window::Centred { centre: [centre, 0.0], height: 2.0 * self.half_height }
    }
}

fn backdrop(r: &TableRegion, v: &Views, shapes: &mut Vec<Shape>) {
    let border = crate::figures::region_outline(r);
    shapes.push(Shape::Line { points: border.iter().map(|p| v.top(*p)).collect(), colour: Colour::Yellow });
    let table = [[v.x_range[0], 0.0, r.table_z], [v.x_range[1], 0.0, r.table_z]];
    shapes.push(Shape::Line { points: table.iter().map(|p| v.front(*p)).collect(), colour: Colour::Yellow });
    // The gripper's height over the region's x extent.
    let (lo, hi) = border.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[0]), hi.max(p[0])));
    let height = [[lo, 0.0, r.z()], [hi, 0.0, r.z()]];
    shapes.push(Shape::Line { points: height.iter().map(|p| v.front(*p)).collect(), colour: Colour::DarkGray });
    let label_y = v.half_height * 0.92;
    for (x, text) in [(v.x_range[0], "top (x-y)"), (v.x_range[0] + v.front_dx, "front (x-z)")] {
        shapes.push(Shape::Label { at: [x, label_y], text: text.into(), colour: Colour::Gray });
    }
}

/// An arm and its trace in both views.
fn arm_shapes(v: &Views, shapes: &mut Vec<Shape>, points: &[[f64; 3]], trace: &[[f64; 3]], colours: [Colour; 3]) {
    for view in [Views::top as fn(&Views, [f64; 3]) -> [f64; 2], Views::front] {
        shapes.push(Shape::Line { points: trace.iter().map(|p| view(v, *p)).collect(), colour: colours[0] });
        let joints: Vec<[f64; 2]> = points.iter().map(|p| view(v, *p)).collect();
        Picture::arm(shapes, &joints, colours[1], colours[2]);
    }
}

/// The pictured shapes: the region and the table, the teacher ghost (grey), the agent.
pub fn shapes(live: &TabletopLive) -> Vec<Shape> {
    let v = Views::of(live.region());
    let mut shapes = Vec::new();
    backdrop(live.region(), &v, &mut shapes);
    shapes.push(Shape::Layer);
    let (trace, ghost_trace) = live.traces();
    if let Some((teacher, q)) = live.ghost() {
        let colours = [Colour::DarkGray, Colour::DarkGray, Colour::Gray];
        arm_shapes(&v, &mut shapes, &points(&teacher.arm, q), ghost_trace, colours);
        shapes.push(Shape::Layer);
    }
    let colours = [Colour::Magenta, Colour::Cyan, Colour::White];
    arm_shapes(&v, &mut shapes, &points(&live.active().arm, live.q()), trace, colours);
    shapes
}

/// The scene in 3-D: the table (a grid of side 2.4 R about the arms' base), the region's
/// outline at the gripper's height, the teacher ghost (grey) and the agent with their traces.
pub fn solid(live: &TabletopLive) -> Solid {
    let r = live.region();
    let side = 1.2 * r.outer_radius;
    let mut shapes = Vec::new();
    // The table as a grid of 7 lines each way, so that depth reads as the camera turns.
    for k in 0..7 {
        let t = -side + side * k as f64 / 3.0;
        for line in [[[t, -side], [t, side]], [[-side, t], [side, t]]] {
            let points = line.iter().map(|c| [c[0], c[1], r.table_z]).collect();
            shapes.push(SolidShape::Line { points, colour: Colour::DarkGray });
        }
    }
    shapes.push(SolidShape::Line { points: crate::figures::region_outline(r), colour: Colour::Yellow });
    let mut solid = Solid {
        shapes,
        centre: [0.5 * r.outer_radius, 0.0, r.table_z + 0.35 * r.outer_radius],
        radius: 1.2 * r.outer_radius,
    };
    let (trace, ghost_trace) = live.traces();
    if let Some((teacher, q)) = live.ghost() {
        solid.shapes.push(SolidShape::Line { points: ghost_trace.to_vec(), colour: Colour::DarkGray });
        solid.arm(&points(&teacher.arm, q), Colour::DarkGray, Colour::Gray);
    }
    solid.shapes.push(SolidShape::Line { points: trace.to_vec(), colour: Colour::Magenta });
    solid.arm(&points(&live.active().arm, live.q()), Colour::Cyan, Colour::White);
    solid
}
