//! Tests of the Tennis physics, rewards, seeding and layout.

use super::*;

fn chain4() -> PlanarChain {
    PlanarChain::uniform(4, 1.0).unwrap()
}

/// A 1R arm of length 1 lying along +x at q = 0: a bat whose geometry is easy to reason about.
fn one_link(gravity: f64) -> TennisEnv {
    let cfg = TennisConfig { gravity, start_posture: vec![0.0], ..TennisConfig::default() };
    TennisEnv::new(PlanarChain::new(vec![1.0]).unwrap(), cfg, 1).unwrap()
}

fn set_ball(env: &mut TennisEnv, q: Vec<f64>, ball: [f64; 2], v: [f64; 2], target: f64) {
    let s = TennisState { q, ball, ball_velocity: v, target, steps: 0, bounces: 0 };
    env.set_state(0, &s);
}

fn step(env: &mut TennisEnv, action: &[f32]) -> StepOutput {
    let mut out = StepOutput::new(env.num_envs(), env.obs_dim());
    env.step(action, &mut out);
    out
}

#[test]
fn free_flight_matches_ballistic_formula() {
    let mut env = TennisEnv::new(chain4(), TennisConfig::default(), 1).unwrap();
    let (p0, v0) = ([1.0, 2.0], [-1.0, 1.0]);
    set_ball(&mut env, TennisConfig::default().start_posture, p0, v0, 1.0);
    for _ in 0..25 {
        let out = step(&mut env, &[0.0; 4]);
        assert!(!out.terminated[0] && !env.info()[0].bat_contact);
    }
    let (t, g) = (0.5, 9.81);
    let s = env.state(0);
    // The sub-step is exact for constant gravity, so only rounding error remains.
    assert!((s.ball[0] - (p0[0] + v0[0] * t)).abs() < 1e-9, "{:?}", s.ball);
    assert!((s.ball[1] - (p0[1] + v0[1] * t - 0.5 * g * t * t)).abs() < 1e-9, "{:?}", s.ball);
    assert!((s.ball_velocity[1] - (v0[1] - g * t)).abs() < 1e-9);
}

#[test]
fn wall_restitution() {
    let mut env = TennisEnv::new(chain4(), TennisConfig::default(), 1).unwrap();
    set_ball(&mut env, TennisConfig::default().start_posture, [1.3, 1.0], [3.0, 0.5], 1.0);
    let mut hits = 0;
    for _ in 0..10 {
        step(&mut env, &[0.0; 4]);
        hits += env.info()[0].wall_contact.is_some() as usize;
    }
    assert_eq!(hits, 1);
    let s = env.state(0);
    // Gravity acts on y only, so vx is exactly -e vx_in.
    assert!((s.ball_velocity[0] + 0.9 * 3.0).abs() < 1e-9, "{:?}", s.ball_velocity);
    assert_eq!(s.bounces, 1);
    assert!(s.ball[0] + 0.05 <= 1.5 + 1e-12);
}

#[test]
fn still_bat_restitution() {
    let mut env = one_link(0.0);
    set_ball(&mut env, vec![0.0], [0.5, 0.3], [0.0, -2.0], 1.0);
    let (mut contacts, mut strikes) = (0, vec![]);
    for _ in 0..20 {
        step(&mut env, &[0.0]);
        contacts += env.info()[0].bat_contact as usize;
        strikes.extend(env.info()[0].bat_strike);
    }
    assert_eq!(contacts, 1);
    // Straight down onto the face of a still bat lying along +x.
    let [strike] = strikes[..] else { panic!("one strike expected, got {strikes:?}") };
    assert!((strike.point[0] - 0.5).abs() < 1e-12 && strike.point[1].abs() < 1e-12, "{strike:?}");
    assert_eq!((strike.normal, strike.on_face, strike.normal_speed), ([0.0, 1.0], true, 0.0));
    assert!((strike.along - 0.5).abs() < 1e-12);
    let s = env.state(0);
    assert!((s.ball_velocity[1] - 0.8 * 2.0).abs() < 1e-9, "{:?}", s.ball_velocity);
    assert!(s.ball_velocity[0].abs() < 1e-12);
}

#[test]
fn swinging_bat_gives_the_predicted_speed() {
    // A 1R bat turning at +5 rad/s strikes a ball at rest; gravity off.
    let mut env = one_link(0.0);
    let b = [0.5, 0.2];
    set_ball(&mut env, vec![0.0], b, [0.0, 0.0], 1.0);
    let (omega, h, r, e) = (5.0, 0.02 / 5.0, 0.05, 0.8);
    // By hand: the first sub-step k whose bat angle brings the blade within r of the ball. In
    // the bat's frame the ball moves from (u0, w0) to (u1, w1) over that sub-step and touches
    // where w = r (the swept test interpolates linearly); the blade point there, at u from the
    // joint, moves at omega u along the normal, so the ball leaves with (1 + e) omega u.
    let local = |th: f64| [b[0] * th.cos() + b[1] * th.sin(), -b[0] * th.sin() + b[1] * th.cos()];
    let mut k = 1;
    let (u, n) = loop {
        let th = omega * h * k as f64;
        let (p0, p1) = (local(omega * h * (k - 1) as f64), local(th));
        if p1[1] < r {
            let s = (p0[1] - r) / (p0[1] - p1[1]);
            break (p0[0] + s * (p1[0] - p0[0]), [-th.sin(), th.cos()]);
        }
        k += 1;
    };
    let expected = (1.0 + e) * omega * u;
    let (mut hit, mut strike) = (false, None);
    for _ in 0..3 {
        step(&mut env, &[1.0]);
        hit |= env.info()[0].bat_contact;
        strike = strike.or(env.info()[0].bat_strike);
    }
    assert!(hit);
    // The strike records the touching point u along the blade, the blade's normal there and the
    // point's speed along it: what another bat would have to present to send the ball the same way.
    let strike = strike.expect("the hit is recorded");
    assert!(strike.on_face && (strike.along - u).abs() < 1e-9, "{strike:?} vs u {u}");
    assert!((strike.normal[0] - n[0]).abs() < 1e-9 && (strike.normal[1] - n[1]).abs() < 1e-9, "{strike:?}");
    assert!((strike.normal_speed - omega * u).abs() < 1e-9, "{strike:?}");
    let v = env.state(0).ball_velocity;
    assert!(
        (v[0] - expected * n[0]).abs() < 1e-9 && (v[1] - expected * n[1]).abs() < 1e-9,
        "{v:?} vs {expected} {n:?}"
    );
    // What the ball terms of the transfer read: the ball before and after, its centre at the
    // contact, and the contact's sub-step (k counts sub-steps from the first step's start).
    assert_eq!((strike.ball_in, strike.ball_out), ([0.0, 0.0], v));
    let centre = [strike.point[0] + r * n[0], strike.point[1] + r * n[1]];
    assert!((strike.centre[0] - centre[0]).abs() < 1e-9 && (strike.centre[1] - centre[1]).abs() < 1e-9);
    let substep = (k - 1) % 5 + 1;
    assert!((strike.time - substep as f64 * h).abs() < 1e-12, "{} vs sub-step {substep}", strike.time);
}

/// Bat geometry of game 0 now: last joint, unit direction, left normal.
fn bat_of(env: &TennisEnv) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let q = env.state(0).q;
    let p = env_chain(env).joint_positions(&q);
    let (a, b) = (p[p.len() - 2], p[p.len() - 1]);
    let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let dir = [(b[0] - a[0]) / l, (b[1] - a[1]) / l];
    (a, dir, [-dir[1], dir[0]])
}

fn env_chain(env: &TennisEnv) -> PlanarChain {
    PlanarChain::new(env.links.clone()).unwrap()
}

#[test]
fn fast_bat_does_not_tunnel() {
    // All joints at full speed (the bat's far end moves at several m/s, up to ~5 cm a sub-step)
    // against balls placed in its path, some coming at it: every ball must be hit and end on
    // the near side. Without the side memory in `physics::substep` some of these pass through.
    let cfg = TennisConfig { gravity: 0.0, ..TennisConfig::default() };
    let posture = cfg.start_posture.clone();
    let mut cases = 0;
    for &u in &[0.05, 0.1, 0.15, 0.2, 0.24] {
        for gap_mm in (0..=60).step_by(3) {
            for &incoming in &[0.0, 3.0] {
                let mut env = TennisEnv::new(chain4(), cfg.clone(), 1).unwrap();
                set_ball(&mut env, posture.clone(), [0.0; 2], [0.0; 2], 1.0);
                let (a, dir, nrm) = bat_of(&env);
                let off = 0.05 + gap_mm as f64 * 1e-3;
                let p = [a[0] + u * dir[0] + off * nrm[0], a[1] + u * dir[1] + off * nrm[1]];
                set_ball(&mut env, posture.clone(), p, [-incoming * nrm[0], -incoming * nrm[1]], 1.0);
                // Check right after the first hit: later the spinning bat may come round again.
                let mut hit = false;
                for _ in 0..4 {
                    step(&mut env, &[1.0; 4]);
                    hit = env.info()[0].bat_contact;
                    if hit {
                        break;
                    }
                }
                let s = env.state(0);
                let (a, _, nrm) = bat_of(&env);
                let w = (s.ball[0] - a[0]) * nrm[0] + (s.ball[1] - a[1]) * nrm[1];
                let along = (s.ball[0] - a[0]) * nrm[1] - (s.ball[1] - a[1]) * nrm[0];
                assert!(hit, "u {u} gap {gap_mm} mm incoming {incoming}: never hit");
                // Beyond the tip a ball struck by the bat's end may be behind the blade's line.
                let over_blade = (0.0..=0.25).contains(&along);
                assert!(
                    w > 0.0 || !over_blade,
                    "u {u} gap {gap_mm} mm incoming {incoming}: ball went through (w = {w})"
                );
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 5 * 21 * 2);
}

fn random_actions(rng: &mut Rng, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.uniform(-1.0, 1.0) as f32).collect()
}

/// Observations, rewards and done flags of every step.
type Trace = (Vec<Vec<f32>>, Vec<Vec<f32>>, Vec<Vec<bool>>);

fn run(seed: u64, steps: usize) -> Trace {
    let mut env = TennisEnv::new(chain4(), TennisConfig { max_steps: 100, ..TennisConfig::default() }, 8).unwrap();
    let mut obs = vec![0.0; 8 * env.obs_dim()];
    env.reset(seed, &mut obs);
    let mut out = StepOutput::new(8, env.obs_dim());
    let mut rng = Rng::seed_from(99);
    let (mut o, mut r, mut d) = (vec![obs], vec![], vec![]);
    for _ in 0..steps {
        env.step(&random_actions(&mut rng, 8 * 4), &mut out);
        o.push(out.obs.clone());
        r.push(out.rewards.clone());
        d.push(out.terminated.iter().zip(&out.truncated).map(|(a, b)| *a || *b).collect());
    }
    (o, r, d)
}

#[test]
fn seeds_reproduce_games() {
    let a = run(7, 300);
    assert_eq!(a, run(7, 300));
    let b = run(8, 300);
    assert_ne!(a.0[0], b.0[0]);
    // Games end (ball falls, time limit) and are re-served within 300 steps.
    assert!(a.2.iter().flatten().any(|&d| d));
}

#[test]
fn reward_of_a_crafted_wall_impact() {
    let cfg = TennisConfig { gravity: 0.0, ..TennisConfig::default() };
    let (rw, posture) = (cfg.reward.clone(), cfg.start_posture.clone());
    let mut env = TennisEnv::new(chain4(), cfg, 1).unwrap();
    set_ball(&mut env, posture.clone(), [1.44, 0.8], [2.0, 0.0], 0.8);
    let out = step(&mut env, &[0.0; 4]);
    assert_eq!(env.info()[0].wall_contact, Some(0.8));
    let want = rw.alpha + rw.beta + rw.gamma;
    assert!((out.rewards[0] as f64 - want).abs() < 1e-6, "{} vs {want}", out.rewards[0]);
    // One sigma off the target: gamma exp(-1).
    set_ball(&mut env, posture, [1.44, 0.8 + rw.sigma], [2.0, 0.0], 0.8);
    let out = step(&mut env, &[0.0; 4]);
    let want = rw.alpha + rw.beta + rw.gamma * (-1.0f64).exp();
    assert!((out.rewards[0] as f64 - want).abs() < 1e-5, "{} vs {want}", out.rewards[0]);
    // No contact: alpha only.
    let out = step(&mut env, &[0.0; 4]);
    assert!((out.rewards[0] as f64 - rw.alpha).abs() < 1e-7);
}

#[test]
fn shaping_only_in_training_mode() {
    // A ball dropped on a bat tilted up towards the wall bounces towards it: a shaped hit.
    let th: f64 = -0.3;
    let mut rewards = vec![];
    for training in [true, false] {
        let mut env = one_link(0.0);
        env.set_training_reward(training);
        let b = [0.5 * th.cos() - 0.2 * th.sin(), 0.5 * th.sin() + 0.2 * th.cos()];
        set_ball(&mut env, vec![th], b, [0.0, -3.0], 1.0);
        let mut total = 0.0;
        let mut shaped = 0;
        for _ in 0..5 {
            let out = step(&mut env, &[0.0]);
            let i = env.info()[0];
            total += out.rewards[0] as f64 - i.paper_reward;
            shaped += (i.shaping > 0.0) as usize;
            assert!(i.paper_reward <= 0.01 + 1e-12);
        }
        assert_eq!(shaped, 1);
        assert!(env.state(0).ball_velocity[0] > 0.0);
        rewards.push(total);
    }
    let bonus = TennisReward::default().hit_bonus;
    assert!((rewards[0] - bonus).abs() < 1e-6 && rewards[1].abs() < 1e-6, "{rewards:?}");
}

#[test]
fn observation_layout() {
    for dof in [3, 4, 5] {
        let cfg = TennisConfig { start_posture: default_posture(dof), ..TennisConfig::default() };
        let mut env = TennisEnv::new(PlanarChain::uniform(dof, 1.0).unwrap(), cfg, 2).unwrap();
        assert_eq!((env.obs_dim(), env.action_dim()), (dof + 5, dof));
        let q: Vec<f64> = (0..dof).map(|i| 0.1 * i as f64).collect();
        let s = TennisState {
            q: q.clone(),
            ball: [1.1, 1.2],
            ball_velocity: [-1.5, 0.5],
            target: 0.7,
            steps: 0,
            bounces: 0,
        };
        env.set_state(1, &s);
        let mut out = StepOutput::new(2, dof + 5);
        env.step(&vec![0.0; 2 * dof], &mut out);
        let s = env.state(1);
        let row = &out.obs[dof + 5..];
        let want: Vec<f32> =
            s.q.iter().chain(&s.ball).chain(&s.ball_velocity).chain([&0.7]).map(|&x| x as f32).collect();
        assert_eq!(row, &want[..]);
        assert_eq!(&out.final_obs[dof + 5..], row);
    }
}

#[test]
fn ended_games_are_reserved_and_config_is_checked() {
    let mut env = TennisEnv::new(chain4(), TennisConfig::default(), 1).unwrap();
    let posture = TennisConfig::default().start_posture;
    set_ball(&mut env, posture.clone(), [1.0, -0.29], [0.0, -1.0], 1.0);
    let out = step(&mut env, &[0.0; 4]);
    assert!(out.terminated[0] && !out.truncated[0]);
    assert!(out.final_obs[5] < -0.3 && out.obs[5] >= 1.0, "{:?}", out);
    assert_eq!(env.state(0).q, posture);
    let s = TennisState { q: posture, ball: [1.0, 3.0], ball_velocity: [0.0; 2], target: 1.0, steps: 1499, bounces: 0 };
    env.set_state(0, &s);
    let out = step(&mut env, &[0.0; 4]);
    assert!(out.truncated[0] && !out.terminated[0]);
    let bad = TennisConfig { substeps: 0, ..TennisConfig::default() };
    assert!(bad.validate(4).unwrap_err().contains("substeps"));
    assert!(TennisConfig::default().validate(3).unwrap_err().contains("start_posture"));
    let json = serde_json::to_string(&TennisConfig::default()).unwrap();
    // serde_json may round the last bit of a float, so the posture is compared with a tolerance.
    let mut back: TennisConfig = serde_json::from_str(&json).unwrap();
    let d = TennisConfig::default();
    assert!(back.start_posture.iter().zip(&d.start_posture).all(|(a, b)| (a - b).abs() < 1e-12));
    back.start_posture = d.start_posture.clone();
    assert_eq!(back, d);
}

#[test]
#[ignore = "timing; run with --ignored --nocapture in release"]
fn steps_per_second() {
    let ne = 64;
    let mut env = TennisEnv::new(chain4(), TennisConfig::default(), ne).unwrap();
    let mut obs = vec![0.0; ne * env.obs_dim()];
    env.reset(1, &mut obs);
    let mut rng = Rng::seed_from(2);
    let actions: Vec<Vec<f32>> = (0..256).map(|_| random_actions(&mut rng, ne * 4)).collect();
    let mut out = StepOutput::new(ne, env.obs_dim());
    let steps = 20_000;
    let t = std::time::Instant::now();
    for i in 0..steps {
        env.step(&actions[i % actions.len()], &mut out);
    }
    let secs = t.elapsed().as_secs_f64();
    println!("tennis 4R, {ne} games: {:.2} M env steps/s", (steps * ne) as f64 / secs / 1e6);
}

/// Still-arm actions for 4R games: the serves alone decide the games.
fn noisy_run(std: f64, games: usize, steps: usize) -> (TennisEnv, Vec<f32>) {
    let mut env = TennisEnv::new(chain4(), TennisConfig::default(), games).unwrap();
    env.set_action_noise(std);
    let mut obs = vec![0.0; games * env.obs_dim()];
    env.reset(5, &mut obs);
    let first = obs.clone();
    let mut out = StepOutput::new(games, env.obs_dim());
    for _ in 0..steps {
        env.step(&vec![0.0; games * 4], &mut out);
    }
    (env, first)
}

#[test]
fn action_noise_moves_the_joints_but_not_the_serves() {
    let (quiet, first_quiet) = noisy_run(0.0, 8, 50);
    let (noisy, first_noisy) = noisy_run(0.2, 8, 50);
    // The noise has its own random stream: the same seed serves the same balls.
    assert_eq!(first_quiet, first_noisy);
    assert_eq!(quiet.action_noise().steps, 0);
    assert_eq!(quiet.action_noise().mean_tip_displacement(), 0.0);
    assert_eq!(noisy.action_noise().steps, 8 * 50);
    // A still arm stays put without noise and wanders with it.
    let posture = TennisConfig::default().start_posture;
    assert_eq!(quiet.state(0).q, posture);
    assert!(noisy.state(0).q.iter().zip(&posture).any(|(a, b)| (a - b).abs() > 1e-3));
}

#[test]
fn noise_tip_displacement_scales_with_the_noise() {
    let d = |std: f64| noisy_run(std, 16, 100).0.action_noise().mean_tip_displacement();
    let (small, large) = (d(0.1), d(0.2));
    // Per step dq = std * dt per joint; the tip moves by |J dq|, of the order of L * std * dt.
    assert!(small > 0.1 * 0.02 * 0.3 && small < 0.1 * 0.02 * 3.0, "{small}");
    // Linear in the noise for noise this small (the same normal draws, twice as large).
    assert!((large / small - 2.0).abs() < 0.05, "{small} {large}");
}
