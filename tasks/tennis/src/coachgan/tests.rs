//! CoachGAN: the ISV samples of recorded games, and a teacher pair and a student generator that
//! learn a known contact map.

use tsl_kinematics::PlanarChain;
use tsl_models::{DeviceKind, OptimConfig, Silent};
use tsl_rng::Rng;
use tsl_transfer::testing::device_rng;

use super::*;
use crate::coachgan::isv::{IsvSample, isv_samples};
use crate::env::{RecordedStep, TennisState};

fn step(before_x: f32, ball: [f64; 4], q: Vec<f64>, wall: bool, bat: bool) -> RecordedStep {
    let mut obs = vec![0.0f32; q.len() + 5];
    obs[q.len()] = before_x;
    let after = TennisState {
        q,
        ball: [ball[0], ball[1]],
        ball_velocity: [ball[2], ball[3]],
        target: 1.0,
        steps: 0,
        bounces: 0,
    };
    let (wall_contact, bat_strike) = (wall.then_some(1.0), None);
    RecordedStep { obs, action: vec![0.0; 2], after, wall_contact, bat_contact: bat, bat_strike }
}

#[test]
fn a_contact_after_the_ball_crossed_the_line_is_one_sample() {
    let chain = PlanarChain::new(vec![0.5, 0.5]).unwrap();
    let q = vec![0.3, 0.4];
    let crossing = [0.95, 0.8, -2.0, 0.1];
    let game = vec![
        step(1.2, [1.1, 0.8, -2.0, 0.0], q.clone(), false, false),
        step(1.1, crossing, q.clone(), false, false),
        step(0.95, [0.9, 0.8, -2.0, 0.0], q.clone(), false, true),
        // Hit twice: counted once.
        step(0.9, [0.92, 0.8, 2.0, 0.0], q.clone(), false, true),
        // Crossing, then the wall before any contact: no sample.
        step(1.1, [0.99, 0.5, -1.0, 0.0], q.clone(), false, false),
        step(0.99, [0.98, 0.5, -1.0, 0.0], q.clone(), true, false),
        step(0.98, [0.97, 0.5, -1.0, 0.0], q.clone(), false, true),
        // Going away from the arm is no crossing.
        step(1.1, [0.99, 0.5, 1.0, 0.0], q.clone(), false, false),
        step(0.99, [1.0, 0.5, 1.0, 0.0], q.clone(), false, true),
    ];
    let samples = isv_samples(&[game], &chain, 1.0);
    assert_eq!(samples, [IsvSample { ball: crossing, tip: chain.effector(&q) }]);
}

/// The contact map of the synthetic task: tip = (0.5 + 0.15 x, 0.35 + 0.15 y) of the ball (x, y).
fn contacts(n: usize, rng: &mut Rng) -> Vec<IsvSample> {
    (0..n)
        .map(|_| {
            let ball =
                [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-3.0, -1.0), rng.uniform(-1.0, 1.0)];
            IsvSample { ball, tip: [0.5 + 0.15 * ball[0], 0.35 + 0.15 * ball[1]] }
        })
        .collect()
}

fn median_error(p: &Proposer, samples: &[IsvSample]) -> f64 {
    let mut rng = Rng::seed_from(5);
    let mut e: Vec<f64> = samples
        .iter()
        .map(|s| {
            let tip = p.propose(&s.ball, 8, &mut rng).tip;
            (tip[0] - s.tip[0]).hypot(tip[1] - s.tip[1])
        })
        .collect();
    e.sort_by(f64::total_cmp);
    e[e.len() / 2]
}

/// Settings with one hidden layer of `width`, Adam at 1e-3 and 8 proposals.
fn settings(width: usize, teacher_steps: usize, student_steps: usize, batch: usize) -> CoachGanConfig {
    let optim = OptimConfig { lr: 1e-3, ..OptimConfig::default() };
    CoachGanConfig {
        line_x: 1.0,
        games: 1,
        heldout_games: 1,
        noise_dim: 2,
        hidden: vec![width],
        teacher: GanTraining { steps: teacher_steps, batch, optim: optim.clone() },
        student: GanTraining { steps: student_steps, batch, optim },
        proposals: 8,
        serves: 1,
    }
}

#[test]
fn the_teacher_pair_and_a_student_against_its_frozen_critic_learn_the_contact_map() {
    let _rng = device_rng();
    let device = DeviceKind::Ndarray.device().unwrap();
    let autodiff = device.clone().autodiff();
    // 600 teacher steps left the teacher's median error between 1.6 and 9.8 cm over seeds 0-7
    // (so a CPU's rounding could fail it); 1200 give 0.4-1.2 cm, the student 0.3-0.6 cm.
    let config = settings(32, 1200, 1200, 128);
    let mut rng = Rng::seed_from(1);
    let (train, heldout) = (contacts(2000, &mut rng), contacts(100, &mut rng));
    let data = IsvData::new(&train);
    let teacher_chain = PlanarChain::new(vec![0.25; 4]).unwrap();
    let (pair, history) = train_teacher_pair(&teacher_chain, &data, &config, &autodiff, 2, &mut Silent).unwrap();
    assert_eq!(history.len(), 1200);
    assert!(history.iter().all(|r| r.part(CRITIC_LOSS).is_finite() && r.part(GENERATOR_LOSS).is_finite()));
    let proposer = |generator: &tsl_models::Decoder, chain: &PlanarChain| Proposer {
        generator: tsl_models::DenseMlp::from_mlp(generator.mlp()),
        critic: tsl_models::DenseMlp::from_mlp(pair.critic.mlp()),
        chain: chain.clone(),
        scale: data.scale,
        noise_dim: 2,
    };
    let teacher = median_error(&proposer(&pair.generator, &teacher_chain), &heldout);
    // The critic rates the true contact above a tip far from it.
    let critic = proposer(&pair.generator, &teacher_chain);
    let s = heldout[0];
    assert!(critic.score(s.tip, &s.ball) > critic.score([s.tip[0] - 0.4, s.tip[1] + 0.4], &s.ball));

    let student_chain = PlanarChain::new(vec![0.4, 0.35, 0.25]).unwrap();
    let (student, losses) =
        train_student_generator(&student_chain, &pair.critic, &data.scale, &config, &autodiff, 3, &mut Silent).unwrap();
    autodiff.seed(4);
    let untrained = tsl_models::Decoder::new(&generator_shape(&config, 3), &autodiff);
    let (trained, random) = (
        median_error(&proposer(&student, &student_chain), &heldout),
        median_error(&proposer(&untrained, &student_chain), &heldout),
    );
    let first: f64 = losses[..20].iter().map(|r| r.loss).sum::<f64>() / 20.0;
    let last: f64 = losses[losses.len() - 20..].iter().map(|r| r.loss).sum::<f64>() / 20.0;
    assert!(last < first, "the student fools the critic more as it learns: {first} -> {last}");
    assert!(teacher < 0.05 && trained < 0.05, "teacher {teacher}, student {trained}: within 5 cm of the map");
    assert!(trained * 3.0 < random, "the student ({trained}) beats its untrained self ({random}) 3x");
}

#[test]
fn coachgan_settings_are_checked() {
    let ok = settings(8, 1, 1, 1);
    assert!(ok.validate().is_ok());
    assert!(CoachGanConfig { line_x: f64::NAN, ..ok.clone() }.validate().unwrap_err().contains("line_x"));
    assert!(CoachGanConfig { proposals: 0, ..ok.clone() }.validate().is_err());
    let mut zero = ok;
    zero.student.batch = 0;
    assert!(zero.validate().unwrap_err().contains("student"));
}
