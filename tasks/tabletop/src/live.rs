//! The tabletop task live: a decoder D(z, q) moves a real arm within its limits,
//! q' = clip(q + dt v_max clamp(D(z, q), -1, 1)) (its [`ArmMotion`](crate::limits::ArmMotion)),
//! while a person holds a 2-D z; the teacher can follow as a ghost from the same gripper pose
//! with the same z. The picture shows the scene from above (x-y, with the region's arcs) and
//! from the front (x-z, with the table), side by side in one plane.

use serde::{Deserialize, Serialize};
use tsl_assist::{Colour, LiveInput, LiveScene, Picture, Shape, Window, agent_index, start_rng, tagged_state};
use tsl_kinematics::Pose;
use tsl_models::DenseMlp;
use tsl_transfer::JointStep;

use crate::arm::SpatialArm;
use crate::expert::TableExpert;
use crate::pose_loss::geodesic_angle;
use crate::region::TableRegion;

/// Tool positions kept for the drawn trace.
pub const TRACE_LEN: usize = 400;
/// Teacher starts drawn before giving up on one the agent in control reaches too.
const START_TRIES: usize = 20;

/// A tabletop decoder and the arm it moves.
#[derive(Debug, Clone)]
pub struct TabletopAgent {
    /// `teacher`, the student's name (`ur5e`) or `random-ur5e`.
    pub name: String,
    pub arm: SpatialArm,
    pub decoder: DenseMlp,
}

impl TabletopAgent {
    /// Refuses a decoder whose widths do not fit the arm (z first, then the joint angles).
    pub fn new(name: &str, arm: SpatialArm, decoder: DenseMlp) -> Result<Self, String> {
        let n = arm.dof();
        if decoder.output_dim() != n || decoder.input_dim() <= n {
            return Err(format!(
                "agent `{name}`: the decoder takes {} inputs and gives {}; the {n}-joint arm needs z + {n} and {n}",
                decoder.input_dim(),
                decoder.output_dim()
            ));
        }
        Ok(Self { name: name.to_string(), arm, decoder })
    }

    pub fn latent_dim(&self) -> usize {
        self.decoder.input_dim() - self.arm.dof()
    }

    /// One control step: the decoder's action through the arm's velocity clamp and position
    /// limits, as in training and evaluation.
    pub fn step(&self, q: &mut [f64], z: &[f64]) {
        let input: Vec<f32> = z.iter().chain(q.iter()).map(|&v| v as f32).collect();
        let action = self.decoder.forward(&input);
        self.arm.motion.step(q, &action);
    }

    /// The arm's joint origins, then its tool point (world, m).
    pub fn points(&self, q: &[f64]) -> Vec<[f64; 3]> {
        let (frames, tool) = self.arm.chain.joint_frames(q).expect("q has one value per joint");
        frames.iter().map(|f| f.position).chain([tool.position]).collect()
    }
}

/// What a recording stores of the tabletop scene after each input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TabletopState {
    pub agent: String,
    pub q: Vec<f64>,
    /// The teacher ghost's joints, when it is shown.
    pub ghost_q: Option<Vec<f64>>,
}

#[derive(Debug, Clone)]
pub struct TabletopLive {
    region: TableRegion,
    /// The teacher first; starts are drawn for its arm.
    agents: Vec<TabletopAgent>,
    active: usize,
    ghost: bool,
    seed: u64,
    resets: u64,
    steps: usize,
    q: Vec<f64>,
    ghost_q: Vec<f64>,
    trace: Vec<[f64; 3]>,
    ghost_trace: Vec<[f64; 3]>,
}

impl TabletopLive {
    /// A scene of `teacher` and `others` with `first` in control, the teacher's ghost beside it
    /// when `ghost`; starts are seeded with `seed`. Every decoder must take the same z.
    pub fn new(
        region: TableRegion,
        teacher: TabletopAgent,
        others: Vec<TabletopAgent>,
        first: &str,
        ghost: bool,
        seed: u64,
    ) -> Result<Self, String> {
        let mut agents = vec![teacher];
        agents.extend(others);
        let latent = agents[0].latent_dim();
        if let Some(a) = agents.iter().find(|a| a.latent_dim() != latent) {
            return Err(format!("agent `{}` takes a {}-D z, the teacher a {latent}-D one", a.name, a.latent_dim()));
        }
        let active = agent_index(&agents.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), first)?;
        let mut scene = Self {
            region,
            agents,
            active,
            ghost,
            seed,
            resets: 0,
            steps: 0,
            q: Vec::new(),
            ghost_q: Vec::new(),
            trace: Vec::new(),
            ghost_trace: Vec::new(),
        };
        scene.start()?;
        Ok(scene)
    }

    pub fn latent_dim(&self) -> usize {
        self.agents[0].latent_dim()
    }

    pub fn region(&self) -> &TableRegion {
        &self.region
    }

    pub fn agents(&self) -> Vec<String> {
        self.agents.iter().map(|a| a.name.clone()).collect()
    }

    pub fn agent(&self) -> &str {
        &self.agents[self.active].name
    }

    /// The agent in control and its arm.
    pub fn active(&self) -> &TabletopAgent {
        &self.agents[self.active]
    }

    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The joint angles of the arm in control.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The gripper pose of the arm in control.
    pub fn pose(&self) -> Pose {
        self.active().arm.pose(&self.q)
    }

    /// The teacher ghost's agent and joints, when shown.
    pub fn ghost(&self) -> Option<(&TabletopAgent, &[f64])> {
        self.ghost.then(|| (&self.agents[0], self.ghost_q.as_slice()))
    }

    /// Tool paths since the last start or switch, oldest first: the agent's and the ghost's.
    pub fn traces(&self) -> (&[[f64; 3]], &[[f64; 3]]) {
        (&self.trace, &self.ghost_trace)
    }

    /// The position (m) and orientation (rad) distances between the two grippers, when the
    /// ghost is shown.
    pub fn ghost_distance(&self) -> Option<(f64, f64)> {
        let (teacher, q) = self.ghost()?;
        let (a, b) = (self.pose(), teacher.arm.pose(q));
        let d = (0..3).map(|i| (a.position[i] - b.position[i]).powi(2)).sum::<f64>().sqrt();
        Some((d, geodesic_angle(&a.rotation, &b.rotation)))
    }

    pub fn apply(&mut self, input: &LiveInput) -> Result<(), String> {
        match input {
            LiveInput::Step { z } => {
                let agent = &self.agents[self.active];
                agent.step(&mut self.q, z);
                push(&mut self.trace, agent.arm.pose(&self.q).position);
                if self.ghost {
                    let teacher = &self.agents[0];
                    teacher.step(&mut self.ghost_q, z);
                    push(&mut self.ghost_trace, teacher.arm.pose(&self.ghost_q).position);
                }
                self.steps += 1;
                Ok(())
            }
            LiveInput::Reset => {
                self.resets += 1;
                self.start()
            }
            LiveInput::Switch { agent } => {
                let names: Vec<&str> = self.agents.iter().map(|a| a.name.as_str()).collect();
                let at = agent_index(&names, agent)?;
                let pose = self.pose();
                self.active = at;
                // The new arm and the ghost get as near the gripper's pose as their IK goes
                // (a pose one arm holds may lie beyond another's reach).
                let q = self.agents[at].arm.place_near_ready(&pose).q;
                let ghost_q = self.agents[0].arm.place_near_ready(&pose).q;
                self.attach(q, ghost_q);
                Ok(())
            }
        }
    }

    pub fn state(&self) -> TabletopState {
        TabletopState {
            agent: self.agent().to_string(),
            q: self.q.clone(),
            ghost_q: self.ghost.then(|| self.ghost_q.clone()),
        }
    }

    /// A start of the teacher in the region (its IK expert's start distribution), the agent in
    /// control reaching the same gripper pose by IK from its ready posture; a start it misses is
    /// drawn again.
    fn start(&mut self) -> Result<(), String> {
        let (q, ghost_q) = self.draw_start()?;
        self.attach(q, ghost_q);
        Ok(())
    }

    /// The joints of the agent in control and of the ghost at this start.
    fn draw_start(&self) -> Result<(Vec<f64>, Vec<f64>), String> {
        let mut rng = start_rng(self.seed, self.resets);
        let teacher = &self.agents[0].arm;
        for _ in 0..START_TRIES {
            let ghost_q = TableExpert::start(&self.region, teacher, &mut rng).map_err(|e| e.to_string())?;
            if self.active == 0 {
                return Ok((ghost_q.clone(), ghost_q));
            }
            let placed = self.active().arm.place_near_ready(&teacher.pose(&ghost_q));
            if placed.converged {
                return Ok((placed.q, ghost_q));
            }
        }
        Err(format!("agent `{}`: its IK missed {START_TRIES} teacher starts in a row", self.agent()))
    }

    /// Puts the agent in control at `q` and the ghost at `ghost_q`; the traces start there.
    fn attach(&mut self, q: Vec<f64>, ghost_q: Vec<f64>) {
        self.trace = vec![self.agents[self.active].arm.pose(&q).position];
        self.ghost_trace = vec![self.agents[0].arm.pose(&ghost_q).position];
        self.q = q;
        self.ghost_q = ghost_q;
    }
}

fn push(trace: &mut Vec<[f64; 3]>, point: [f64; 3]) {
    if trace.len() == TRACE_LEN {
        trace.remove(0);
    }
    trace.push(point);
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

/// The region's border at the gripper's height: outer arc, inner arc back, closed.
fn outline(region: &TableRegion) -> Vec<[f64; 3]> {
    crate::figures::region_outline(region)
}

impl TabletopLive {
    fn backdrop(&self, v: &Views, shapes: &mut Vec<Shape>) {
        let r = &self.region;
        let border = outline(r);
        shapes.push(Shape::Line { points: border.iter().map(|p| v.top(*p)).collect(), colour: Colour::Yellow });
        let table = [[v.x_range[0], 0.0, r.table_z], [v.x_range[1], 0.0, r.table_z]];
        shapes.push(Shape::Line { points: table.iter().map(|p| v.front(*p)).collect(), colour: Colour::Yellow });
        // The gripper's height over the region's x extent.
        let (lo, hi) =
            border.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[0]), hi.max(p[0])));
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
    pub fn shapes(&self) -> Vec<Shape> {
        let v = Views::of(&self.region);
        let mut shapes = Vec::new();
        self.backdrop(&v, &mut shapes);
        shapes.push(Shape::Layer);
        let (trace, ghost_trace) = self.traces();
        if let Some((teacher, q)) = self.ghost() {
            let colours = [Colour::DarkGray, Colour::DarkGray, Colour::Gray];
            Self::arm_shapes(&v, &mut shapes, &teacher.points(q), ghost_trace, colours);
            shapes.push(Shape::Layer);
        }
        let colours = [Colour::Magenta, Colour::Cyan, Colour::White];
        Self::arm_shapes(&v, &mut shapes, &self.active().points(&self.q), trace, colours);
        shapes
    }
}

impl LiveScene for TabletopLive {
    fn task(&self) -> &'static str {
        "tabletop"
    }
    fn latent_dim(&self) -> usize {
        TabletopLive::latent_dim(self)
    }
    fn dt(&self) -> f64 {
        self.region.dt
    }
    fn agents(&self) -> Vec<String> {
        TabletopLive::agents(self)
    }
    fn agent(&self) -> &str {
        TabletopLive::agent(self)
    }
    fn steps(&self) -> usize {
        TabletopLive::steps(self)
    }
    fn apply_input(&mut self, input: &LiveInput) -> Result<(), String> {
        self.apply(input)
    }
    fn state_text(&self) -> String {
        tagged_state("tabletop", &self.state())
    }

    fn window(&self) -> Window {
        Views::of(&self.region).window()
    }

    fn picture(&self, _x: [f64; 2], _y: [f64; 2]) -> Picture {
        let title = match self.ghost() {
            Some(_) => format!(" Tabletop: {} (grey: the teacher on the same z) ", self.agent()),
            None => format!(" Tabletop: {} ", self.agent()),
        };
        Picture { title, shapes: self.shapes(), keys: "arrows/WASD z" }
    }

    fn numbers(&self, z: &[f64], _games_goal: Option<usize>) -> Vec<String> {
        let codes: Vec<String> = z.iter().map(|v| format!("{v:+.2}")).collect();
        let p = self.pose().position;
        let mut lines = vec![
            format!("step {}  {:.1} s", self.steps, self.steps as f64 * self.region.dt),
            format!("z {}", codes.join(" ")),
            format!("gripper {:.0} mm over the table", 1000.0 * (p[2] - self.region.table_z)),
            if self.region.contains(p) { "over the region".into() } else { "off the region".into() },
        ];
        if let Some((d, a)) = self.ghost_distance() {
            lines.push(format!("to teacher {:.1} mm, {:.1} deg", 1000.0 * d, a.to_degrees()));
        }
        lines
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
