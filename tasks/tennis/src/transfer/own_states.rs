//! Tennis pairs at the student's own states, in rounds (beyond the paper: the paper's student
//! never moves before it is trained, and only the teacher's states make pairs).
//!
//! The pure TSL pairs hold only states where the student's bat matches the teacher's; one step
//! off them the student has never learned what to do, and its gap compounds. Here the frozen
//! teacher's recorded games are replayed on the current student ([`shadow_games`]): from its ready
//! pose it decodes each game's code, seeing the ball the teacher saw at the same step (the ball
//! follows the teacher's path, as in every Tennis pair), and moves under its own joint-speed
//! clamp. Every state it reaches becomes a pair with the teacher's state at the same step
//! ([`own_state_pairs`]), so the pair starts where the student's own errors put it; with the
//! gap-closing loss ([`GapTerm::Close`](crate::config::loss::GapTerm)) the student learns to get back onto the
//! teacher's path. Repeated in rounds, this is DAgger (Ross, Gordon and Bagnell, 2011) with the
//! teacher's recorded path as the label: no expert data, no task reward, and the student never
//! plays the environment (the ball is the teacher's).
//!
//! With [`OwnStateLabel::Reattached`] the label is DAgger's own instead: the frozen teacher put at
//! the posture that corresponds one-to-one to the student's ([`lead_posture`], from the student's
//! joints back to the teacher's) and its next steps decoded from there, so the pair starts
//! together and asks the student what the teacher would do in its place. That needs the posture
//! correspondence (`TennisPairConfig::lead`): an IK posture is not the teacher's (the oracle of
//! the `oracle` example keeps the rally only with the correspondence). A student
//! off the correspondence's image puts the teacher's bat tip a little off its own (the miss of
//! [`lead_posture`]).

use serde::{Deserialize, Serialize};
use tsl_models::DenseMlp;
use tsl_transfer::TransferError;
use tsl_transfer::parallel_map;
use tsl_transfer::{StartPool, TransferTask};

use crate::env::BatStrike;
use crate::transfer::pairs::{lead_posture, path_row};
use crate::transfer::{BALL, TennisTransfer};

/// Which teacher state labels a pair at the student's own state ([`own_state_pairs`]).
#[derive(Debug, Clone, Copy)]
pub enum OwnStateLabel<'a> {
    /// The teacher's recorded state at the same step of its game: the pair starts apart, and
    /// with the gap-closing loss the student learns to get back onto the teacher's path.
    Recorded,
    /// The teacher `decoder` put at the posture corresponding to the student's own and rolled
    /// on from there under the game's codes and balls: the pair starts together (up to the
    /// correspondence's miss).
    Reattached { decoder: &'a DenseMlp },
}

/// One whole game the frozen teacher played: its code and its state at every step.
#[derive(Debug, Clone, PartialEq)]
pub struct TeacherGame {
    /// `[steps, latent]`: the code it played under at each step.
    pub codes: Vec<f32>,
    /// `[steps, teacher dof]`: the joints before each step.
    pub joints: Vec<f64>,
    /// `[steps, 4]`: the ball's x, y, vx, vy at the same steps.
    pub balls: Vec<f64>,
    /// `[steps]`: the bat strike during each step (`None`: none); needed only by the ball terms
    /// (empty: not recorded).
    pub strikes: Vec<Option<BatStrike>>,
}

impl TeacherGame {
    pub fn steps(&self) -> usize {
        self.balls.len() / BALL
    }

    fn ball(&self, t: usize) -> &[f64] {
        &self.balls[t * BALL..(t + 1) * BALL]
    }

    fn latent(&self) -> usize {
        self.codes.len() / self.steps().max(1)
    }

    /// The bat strike during step `t`, if recorded.
    fn strike(&self, t: usize) -> Option<&BatStrike> {
        self.strikes.get(t).and_then(Option::as_ref)
    }

    fn code(&self, t: usize) -> &[f32] {
        let latent = self.latent();
        &self.codes[t * latent..(t + 1) * latent]
    }
}

/// One game replayed on the student.
#[derive(Debug, Clone, PartialEq)]
pub struct Shadow {
    /// `[steps, student dof]`: the student's joints before each step.
    pub joints: Vec<f64>,
    /// Steps at which the student had lost the teacher (its bat point more than `max_gap` L from
    /// the teacher's) and was put back onto the teacher's bat pose by the pairs' IK.
    pub resyncs: Vec<usize>,
}

/// Replays every game on the student from `start` (its ready pose), decoding each game's code
/// with the teacher's ball of the same step. Where the student's bat point ends up more than
/// `max_gap` L from the teacher's, it is put back onto the teacher's bat pose (as a pair's
/// student is): states that far off teach nothing, and a lost student can spin its joints far
/// beyond any angle the teacher visits.
pub fn shadow_games(
    task: &TennisTransfer,
    student: &DenseMlp,
    games: &[TeacherGame],
    start: &[f64],
    max_gap: f64,
) -> Result<Vec<Shadow>, TransferError> {
    // Games are independent and the forward treats each row alone, so one game at a time on
    // every core gives the same joints, to the bit, as all of them in one batch.
    parallel_map(games, |_, game| shadow_game(task, student, game, start, max_gap))
}

/// One game of [`shadow_games`].
fn shadow_game(
    task: &TennisTransfer,
    student: &DenseMlp,
    game: &TeacherGame,
    start: &[f64],
    max_gap: f64,
) -> Result<Shadow, TransferError> {
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    let mut q = start.to_vec();
    let mut shadow = Shadow { joints: Vec::with_capacity(game.steps() * ns), resyncs: vec![] };
    let mut input = Vec::with_capacity(game.latent() + ns + BALL);
    for t in 0..game.steps() {
        let teacher_q = &game.joints[t * nt..(t + 1) * nt];
        if point_gap(task, teacher_q, &q) > max_gap {
            q = task.student_posture(teacher_q)?.0;
            shadow.resyncs.push(t);
        }
        shadow.joints.extend(&q);
        input.clear();
        input.extend(game.code(t));
        input.extend(q.iter().chain(game.ball(t)).map(|&v| v as f32));
        task.student_motion.apply(&mut q, &student.forward(&input));
    }
    Ok(shadow)
}

/// The distance / L between the matched bat points ([`BatPoint`](crate::BatPoint)) of the
/// teacher at `teacher_q` and the student at `student_q`.
fn point_gap(task: &TennisTransfer, teacher_q: &[f64], student_q: &[f64]) -> f64 {
    let point = task.weights.bat_point;
    let (a, b) = (point.pose(&task.teacher, teacher_q).0, point.pose(&task.student, student_q).0);
    (a[0] - b[0]).hypot(a[1] - b[1]) / task.student.total_length()
}

/// What the replays showed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShadowStats {
    /// Median bat point distance / L to the teacher over the replayed states.
    pub median_gap: f64,
    /// Median over games of the steps from the serve until the student's bat point first strayed
    /// more than `max_gap` L from the teacher's (then it is put back on the teacher's).
    pub median_steps_held: f64,
    /// Mean re-attachments per game.
    pub resyncs_per_game: f64,
}

/// Pairs at the student's replayed states `shadows` (from [`shadow_games`]): every `every`-th
/// step of each game that has `horizon` more steps, with the teacher's state and path from the
/// same step.
pub fn own_state_pairs(
    task: &TennisTransfer,
    games: &[TeacherGame],
    shadows: &[Shadow],
    horizon: usize,
    every: usize,
    label: OwnStateLabel<'_>,
) -> Result<(StartPool, ShadowStats), TransferError> {
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    if shadows.len() != games.len() || every == 0 {
        return Err(TransferError::Config(format!(
            "own-state pairs: {} replays of {} games, every {every}",
            shadows.len(),
            games.len()
        )));
    }
    if let OwnStateLabel::Reattached { .. } = label
        && task.weights.on_ball()
    {
        return Err(TransferError::Config(
            "the ball terms need the teacher's recorded strikes; reattached own-state labels have none".into(),
        ));
    }
    if task.weights.on_ball() && games.iter().any(|g| g.strikes.len() != g.steps()) {
        return Err(TransferError::Config("the ball terms need every teacher game's bat strikes".into()));
    }
    if let OwnStateLabel::Reattached { decoder } = label {
        let width = games.first().map_or(1, TeacherGame::latent) + nt + BALL;
        if !task.pairs.lead || decoder.input_dim() != width || decoder.output_dim() != nt {
            return Err(TransferError::Config(format!(
                "reattached own-state labels need the posture correspondence (lead: {}) and a {nt}R teacher \
                 decoder of {width} inputs (it takes {} and gives {})",
                task.pairs.lead,
                decoder.input_dim(),
                decoder.output_dim()
            )));
        }
    }
    let mut pool = StartPool {
        teacher: vec![],
        student: vec![],
        codes: vec![],
        teacher_path: vec![],
        teacher_state_dim: nt + BALL,
        student_state_dim: ns + BALL,
        latent_dim: games.first().map_or(1, TeacherGame::latent),
        code_steps: 1,
        horizon,
        path_width: task.path_width(),
        unreachable: 0,
    };
    // Each game's pairs on its own core, joined in game order: the same pool as one pass.
    let parts = parallel_map(games, |g, game| {
        let empty = StartPool { teacher: vec![], student: vec![], codes: vec![], teacher_path: vec![], ..pool };
        Ok::<_, TransferError>(game_pairs(task, game, &shadows[g], empty, horizon, every, label))
    })?;
    let (mut gaps, mut held) = (Vec::new(), Vec::new());
    for (part, game_gaps, game_held) in parts {
        pool.append(part)?;
        gaps.extend(game_gaps);
        held.push(game_held);
    }
    let resyncs = shadows.iter().map(|s| s.resyncs.len()).sum::<usize>() as f64 / shadows.len().max(1) as f64;
    let stats =
        ShadowStats { median_gap: median(&mut gaps), median_steps_held: median(&mut held), resyncs_per_game: resyncs };
    Ok((pool, stats))
}

/// One game's pairs of [`own_state_pairs`], added to `pool`, with the bat point gap / L at
/// each of its steps and the steps until its first re-attachment.
fn game_pairs(
    task: &TennisTransfer,
    game: &TeacherGame,
    shadow: &Shadow,
    mut pool: StartPool,
    horizon: usize,
    every: usize,
    label: OwnStateLabel<'_>,
) -> (StartPool, Vec<f64>, f64) {
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    let teacher_q = |t: usize| &game.joints[t * nt..(t + 1) * nt];
    let student_q = |t: usize| &shadow.joints[t * ns..(t + 1) * ns];
    let steps = game.steps();
    let gaps = (0..steps).map(|t| point_gap(task, teacher_q(t), student_q(t))).collect();
    let held = shadow.resyncs.first().copied().unwrap_or(steps) as f64;
    let starts: Vec<usize> = (0..steps.saturating_sub(horizon)).step_by(every).collect();
    let reattached = match label {
        OwnStateLabel::Recorded => None,
        OwnStateLabel::Reattached { decoder } => Some(reattached_paths(task, decoder, game, shadow, &starts, horizon)),
    };
    for (k, &t) in starts.iter().enumerate() {
        // The labelling teacher's joints `i` steps after the pair's start.
        let q = |i: usize| match &reattached {
            Some(paths) => &paths[k][i * nt..(i + 1) * nt],
            None => teacher_q(t + i),
        };
        pool.teacher.extend(q(0).iter().chain(game.ball(t)).map(|&v| v as f32));
        pool.student.extend(student_q(t).iter().chain(game.ball(t)).map(|&v| v as f32));
        pool.codes.extend(game.code(t));
        for i in 0..=horizon {
            let previous = (i > 0).then(|| q(i - 1));
            // A reattached teacher's path is decoded anew, so its strikes are not recorded.
            let strike = (i > 0 && reattached.is_none()).then(|| game.strike(t + i - 1)).flatten();
            pool.teacher_path.extend(path_row(task, previous, q(i), game.ball(t + i), strike));
        }
    }
    (pool, gaps, held)
}

/// For each start step `t` of `starts`: the teacher's joints at the posture corresponding to the
/// student's replayed joints at `t`, then after each of the next `horizon` steps of the frozen
/// `decoder` under the game's codes and balls (`[(horizon + 1) * teacher dof]` per start).
fn reattached_paths(
    task: &TennisTransfer,
    decoder: &DenseMlp,
    game: &TeacherGame,
    shadow: &Shadow,
    starts: &[usize],
    horizon: usize,
) -> Vec<Vec<f64>> {
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    let mut q: Vec<Vec<f64>> = starts
        .iter()
        .map(|&t| {
            let student_q = &shadow.joints[t * ns..(t + 1) * ns];
            lead_posture(&task.student, student_q, &task.teacher, task.weights.bat_point).q
        })
        .collect();
    let mut paths = q.clone();
    for i in 0..horizon {
        let mut input = Vec::with_capacity(starts.len() * decoder.input_dim());
        for (&t, q) in starts.iter().zip(&q) {
            input.extend(game.code(t + i));
            input.extend(q.iter().chain(game.ball(t + i)).map(|&v| v as f32));
        }
        let actions = decoder.forward(&input);
        for (row, (q, path)) in q.iter_mut().zip(&mut paths).enumerate() {
            task.teacher_motion.apply(q, &actions[row * nt..(row + 1) * nt]);
            path.extend(q.iter());
        }
    }
    paths
}

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

#[cfg(test)]
mod tests {
    use tsl_envs::Arm;
    use tsl_models::{Decoder, DenseMlp, DeviceKind, MlpShape};
    use tsl_rng::Rng;

    use super::*;
    use crate::transfer::loss::TennisWeights;
    use crate::transfer::pairs::TeacherVisits;
    use crate::transfer::task_tests::{DT, arm};
    use crate::transfer::{BatPoint, TennisPairConfig, TennisRobot};
    use tsl_transfer::{JointMotion, TransferTask};

    fn task_with(student: Arm, speed: f64, pairs: TennisPairConfig) -> TennisTransfer {
        TennisTransfer::new(
            TennisRobot { arm: arm("4r", vec![0.25; 4]), max_joint_speed: 5.0 },
            TennisRobot { arm: student, max_joint_speed: speed },
            DT,
            TennisWeights::default(),
            pairs,
        )
        .unwrap()
    }

    fn decoder(dof: usize, seed: u64) -> DenseMlp {
        let device = DeviceKind::Ndarray.device().unwrap();
        let _rng = tsl_transfer::testing::device_rng();
        device.seed(seed);
        DenseMlp::from_mlp(Decoder::new(&MlpShape::new(2 + dof + BALL, &[16, 16], dof), &device).mlp())
    }

    /// A game of the 4R `teacher` decoder against a ball in ballistic flight.
    fn game(teacher: &DenseMlp, steps: usize, seed: u64) -> TeacherGame {
        let motion = JointMotion::Limited { dt: DT, max_joint_speed: 5.0 };
        let mut rng = Rng::seed_from(seed);
        let mut q = crate::env::default_posture(4);
        let mut ball = [rng.uniform(0.4, 1.2), rng.uniform(0.3, 1.0), rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 3.0)];
        let code = rng.normals_f32(2);
        let (mut joints, mut balls, mut codes) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..steps {
            joints.extend(&q);
            balls.extend(ball);
            codes.extend(&code);
            let input: Vec<f32> = code.iter().copied().chain(q.iter().chain(&ball).map(|&v| v as f32)).collect();
            motion.apply(&mut q, &teacher.forward(&input));
            ball = [ball[0] + DT * ball[2], ball[1] + DT * ball[3], ball[2], ball[3] - 9.81 * DT];
        }
        TeacherGame { codes, joints, balls, strikes: vec![] }
    }

    /// A 4R student that is the teacher's twin (`lead`: in posture correspondence), its three games
    /// and their replays on it.
    fn twin_replays(lead: bool) -> (TennisTransfer, DenseMlp, Vec<TeacherGame>, Vec<Shadow>) {
        let teacher = decoder(4, 3);
        let games: Vec<TeacherGame> = (0..3).map(|s| game(&teacher, 30 + 5 * s as usize, s)).collect();
        let pairs = TennisPairConfig { lead, ..TennisPairConfig::default() };
        let twin = task_with(arm("4r", vec![0.25; 4]), 5.0, pairs);
        let start = crate::env::default_posture(4);
        let shadows = shadow_games(&twin, &teacher, &games, &start, 1e-3).unwrap();
        (twin, teacher, games, shadows)
    }

    #[test]
    fn a_student_identical_to_the_teacher_replays_its_games_exactly() {
        let (twin, _, games, shadows) = twin_replays(false);
        for (g, s) in games.iter().zip(&shadows) {
            assert!(s.resyncs.is_empty(), "{:?}", s.resyncs);
            assert_eq!(s.joints.len(), g.joints.len());
            let worst = s.joints.iter().zip(&g.joints).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-5, "the twin strays {worst} rad from the teacher's joints");
        }
        // Its pairs are the teacher's own visits: the same states and paths as the pure TSL pairs.
        let (pool, stats) = own_state_pairs(&twin, &games, &shadows, 2, 1, OwnStateLabel::Recorded).unwrap();
        assert!(stats.median_gap < 1e-5 && stats.resyncs_per_game == 0.0, "{stats:?}");
        assert_eq!(stats.median_steps_held, 35.0);
        let mut visits = TeacherVisits {
            dof: 4,
            latent_dim: 2,
            horizon: 2,
            joints: vec![],
            balls: vec![],
            codes: vec![],
            follows: vec![],
            strikes: vec![],
        };
        for g in &games {
            for t in 0..g.steps() - 2 {
                visits.joints.extend(&g.joints[t * 4..(t + 3) * 4]);
                visits.balls.extend(&g.balls[t * BALL..(t + 3) * BALL]);
                visits.codes.extend(g.code(t));
            }
        }
        let pure = twin.start_pairs(&visits, 2, &mut Rng::seed_from(0)).unwrap();
        assert_eq!((pool.len(), pool.teacher_path.len()), (pure.len(), pure.teacher_path.len()));
        assert_eq!(pool.teacher_path, pure.teacher_path);
        assert_eq!(pool.teacher, pure.teacher);
        // The twin's own states are the teacher's (the pure pairs' IK may pick another posture).
        let worst = pool.student.iter().zip(&pool.teacher).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "{worst}");
    }

    /// `games` games of `steps` steps of the 4R teacher replayed on an untrained 5R (`lead`: in
    /// posture correspondence, top speed 4 rad/s) from the teacher's first bat pose.
    fn untrained_5r_replays(
        lead: bool,
        games: u64,
        steps: usize,
        seed: u64,
        max_gap: f64,
    ) -> (TennisTransfer, DenseMlp, Vec<TeacherGame>, Vec<Shadow>) {
        let teacher = decoder(4, 3);
        let games: Vec<TeacherGame> = (0..games).map(|s| game(&teacher, steps, seed + s)).collect();
        let pairs = TennisPairConfig { lead, ..TennisPairConfig::default() };
        let student = task_with(arm("5r", vec![0.2; 5]), 4.0, pairs);
        let (start, _) = student.student_posture(&games[0].joints[..4]).unwrap();
        let shadows = shadow_games(&student, &decoder(5, 7), &games, &start, max_gap).unwrap();
        (student, teacher, games, shadows)
    }

    #[test]
    fn a_lost_student_is_put_back_on_the_teachers_bat_and_never_strays_further() {
        let max_gap = 0.02;
        let (student, _, games, shadows) = untrained_5r_replays(false, 4, 60, 10, max_gap);
        let resyncs: usize = shadows.iter().map(|s| s.resyncs.len()).sum();
        assert!(resyncs >= 4, "an untrained student should lose a moving teacher, re-attached {resyncs} times");
        for (g, s) in games.iter().zip(&shadows) {
            for t in 0..g.steps() {
                let gap = point_gap(&student, &g.joints[t * 4..(t + 1) * 4], &s.joints[t * 5..(t + 1) * 5]);
                let limit = if s.resyncs.contains(&t) { 1e-4 } else { max_gap };
                assert!(gap <= limit, "step {t}: the student's bat is {gap} L off (resyncs {:?})", s.resyncs);
            }
        }
        // Between re-attachments the student moves by its own decoder, within its speed limit.
        let s = &shadows[0];
        let free = (1..60).find(|t| !s.resyncs.contains(t)).unwrap();
        let step: f64 =
            (0..5).map(|j| (s.joints[free * 5 + j] - s.joints[(free - 1) * 5 + j]).abs()).fold(0.0, f64::max);
        assert!(step > 0.0 && step <= DT * 4.0 + 1e-12, "{step}");
    }

    #[test]
    fn reattached_labels_of_a_twin_are_its_recorded_path() {
        let (twin, teacher, games, shadows) = twin_replays(true);
        let (recorded, _) = own_state_pairs(&twin, &games, &shadows, 2, 1, OwnStateLabel::Recorded).unwrap();
        let label = OwnStateLabel::Reattached { decoder: &teacher };
        let (reattached, _) = own_state_pairs(&twin, &games, &shadows, 2, 1, label).unwrap();
        assert_eq!(recorded.len(), reattached.len());
        let worst = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        // The correspondence maps a 4R onto itself, and the teacher decoded from its own state
        // takes the step it recorded.
        assert!(worst(&recorded.teacher, &reattached.teacher) < 1e-4);
        assert!(worst(&recorded.teacher_path, &reattached.teacher_path) < 1e-4);
    }

    #[test]
    fn reattached_pairs_start_together_and_step_as_the_teacher_decodes() {
        let (student, teacher, games, shadows) = untrained_5r_replays(true, 3, 40, 20, 0.05);
        let (recorded, _) = own_state_pairs(&student, &games, &shadows, 1, 1, OwnStateLabel::Recorded).unwrap();
        let label = OwnStateLabel::Reattached { decoder: &teacher };
        let (pool, _) = own_state_pairs(&student, &games, &shadows, 1, 1, label).unwrap();
        let (tw, sw, pw) = (4 + BALL, 5 + BALL, pool.path_width);
        let as_f64 = |v: &[f32]| v.iter().map(|&x| f64::from(x)).collect::<Vec<f64>>();
        let (mut apart, mut together) = (0.0f64, 0.0f64);
        for p in 0..pool.len() {
            let tq = as_f64(&pool.teacher[p * tw..p * tw + 4]);
            let sq = as_f64(&pool.student[p * sw..p * sw + 5]);
            let (a, b) = (student.teacher.chain.effector(&tq), student.student.chain.effector(&sq));
            // As close as the correspondence reaches from the student's posture (exactly, for a
            // student on its image), with the same bat angle.
            let miss = lead_posture(&student.student, &sq, &student.teacher, BatPoint::Tip).residual;
            together = together.max((a[0] - b[0]).hypot(a[1] - b[1]) - miss);
            let turn = student.teacher.chain.orientation(&tq) - student.student.chain.orientation(&sq);
            assert!(turn.sin().abs() < 1e-5, "pair {p}: the bats differ by {turn} rad");
            let rq = as_f64(&recorded.teacher[p * tw..p * tw + 4]);
            let r = student.teacher.chain.effector(&rq);
            apart = apart.max((r[0] - b[0]).hypot(r[1] - b[1]));
            // The path's next row is the teacher's bat after one decoded, clamped step from there.
            let code = &pool.codes[p * pool.latent_dim..(p + 1) * pool.latent_dim];
            let input: Vec<f32> = code.iter().chain(&pool.teacher[p * tw..(p + 1) * tw]).copied().collect();
            let mut next = tq.clone();
            student.teacher_motion.apply(&mut next, &teacher.forward(&input));
            let tip = student.teacher.chain.effector(&next);
            let row = &pool.teacher_path[(2 * p + 1) * pw..(2 * p + 1) * pw + 3];
            let expected = [tip[0], tip[1], student.teacher.chain.orientation(&next)];
            for (got, want) in row.iter().zip(expected) {
                assert!((f64::from(*got) - want).abs() < 1e-4, "pair {p}: path {row:?}, expected {expected:?}");
            }
        }
        assert!(apart > 0.01, "the untrained student should stray from the recorded teacher ({apart} m)");
        assert!(together < 1e-5, "a reattached teacher holds its bat where the student does ({together} m off)");
    }

    #[test]
    fn reattached_labels_are_refused_without_the_posture_correspondence() {
        let (student, teacher, games, shadows) = untrained_5r_replays(false, 1, 20, 1, 0.05);
        let label = OwnStateLabel::Reattached { decoder: &teacher };
        let err = own_state_pairs(&student, &games, &shadows, 1, 1, label).unwrap_err().to_string();
        assert!(err.contains("posture correspondence"), "{err}");
    }
}
