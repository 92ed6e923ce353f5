//! Players that move z as people's hands do, whatever the target: a person steering the arm
//! sweeps the stick, jumps between levels and holds it anywhere, not only near the aim of the
//! agent's curve (the scripted players of `scripted_players.rs` stay near it).
//!
//! - `sweep`: z runs back and forth over `z_range` at one speed per game, drawn from
//!   `sweep_speed` (z units per second), from a random place and direction.
//! - `jumps`: z holds a level drawn uniformly from `z_range` for a time drawn from `hold_s`, then
//!   jumps to the next level in one step.
//! - `hold`: one level drawn uniformly from `z_range`, held the whole game.
//! - `hands`: a random hand per game, a mixture of the above in pieces of `hold_s`: each piece is
//!   a hold (entered by a jump), a glide to a new level at a speed drawn from `sweep_speed`, or a
//!   sine sweep between two levels at most that fast.
//!
//! These hands are written apart from the training pool's hand model (`tsl_transfer::HandConfig`)
//! so that the evaluation does not share the model the students were trained beside.

use tsl_rng::Rng;

pub use crate::config::players::{HandKind, HandPlayersConfig};

/// One game's codes, `steps` of them, control period `dt` s.
pub fn hand_codes(kind: HandKind, c: &HandPlayersConfig, steps: usize, dt: f64, rng: &mut Rng) -> Vec<f64> {
    let [lo, hi] = c.z_range;
    let mut out = Vec::with_capacity(steps);
    match kind {
        HandKind::Sweep => {
            let speed = rng.uniform(c.sweep_speed[0], c.sweep_speed[1]);
            let mut z = rng.uniform(lo, hi);
            let mut up = rng.uniform(0.0, 1.0) < 0.5;
            while out.len() < steps {
                out.push(z);
                (z, up) = bounce(z + if up { speed * dt } else { -speed * dt }, lo, hi, up);
            }
        }
        HandKind::Jumps => {
            while out.len() < steps {
                let level = rng.uniform(lo, hi);
                out.extend(std::iter::repeat_n(level, hold_steps(c, dt, rng)));
            }
        }
        HandKind::Hold => out.resize(steps, rng.uniform(lo, hi)),
        HandKind::Hands => {
            let mut z = rng.uniform(lo, hi);
            while out.len() < steps {
                let n = hold_steps(c, dt, rng);
                let speed = rng.uniform(c.sweep_speed[0], c.sweep_speed[1]);
                match rng.below(3) {
                    0 => {
                        z = rng.uniform(lo, hi);
                        out.extend(std::iter::repeat_n(z, n));
                    }
                    1 => {
                        let to = rng.uniform(lo, hi);
                        for _ in 0..n {
                            z += (to - z).clamp(-speed * dt, speed * dt);
                            out.push(z);
                        }
                    }
                    _ => {
                        // z = mid + a sin(w t + phase), |dz/dt| = a w <= speed.
                        let (a, b) = (rng.uniform(lo, hi), rng.uniform(lo, hi));
                        let (mid, amp) = (0.5 * (a + b), 0.5 * (a - b).abs().max(1e-3));
                        let (w, phase) = (speed / amp, rng.uniform(0.0, std::f64::consts::TAU));
                        for i in 0..n {
                            z = mid + amp * (w * i as f64 * dt + phase).sin();
                            out.push(z);
                        }
                    }
                }
            }
        }
    }
    out.truncate(steps);
    out
}

/// A time drawn from `hold_s`, in steps (at least one).
fn hold_steps(c: &HandPlayersConfig, dt: f64, rng: &mut Rng) -> usize {
    ((rng.uniform(c.hold_s[0], c.hold_s[1]) / dt).round() as usize).max(1)
}

/// `z` folded back into `[lo, hi]`, turning the direction where it hit an end.
fn bounce(z: f64, lo: f64, hi: f64, up: bool) -> (f64, bool) {
    if z > hi {
        (2.0 * hi - z, false)
    } else if z < lo {
        (2.0 * lo - z, true)
    } else {
        (z, up)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.02;

    fn speeds(z: &[f64]) -> Vec<f64> {
        z.windows(2).map(|w| (w[1] - w[0]).abs() / DT).collect()
    }

    fn codes(kind: HandKind, seed: u64) -> Vec<f64> {
        hand_codes(kind, &HandPlayersConfig::default(), 1500, DT, &mut Rng::seed_from(seed))
    }

    #[test]
    fn a_sweep_covers_the_range_at_one_speed_within_the_bounds() {
        for seed in 0..20 {
            let z = codes(HandKind::Sweep, seed);
            assert_eq!(z.len(), 1500);
            assert!(z.iter().all(|z| (-2.0..=2.0).contains(z)), "seed {seed}");
            let v = speeds(&z);
            let fastest = v.iter().copied().fold(0.0, f64::max);
            assert!((0.25 - 1e-9..=2.0 + 1e-9).contains(&fastest), "seed {seed}: {fastest}");
            // Every step moves at that speed but the turns, which move less.
            assert!(v.iter().all(|&s| s <= fastest + 1e-9));
            assert!(v.iter().filter(|&&s| (s - fastest).abs() < 1e-9).count() > 1400, "seed {seed}");
            // In 30 s, even the slowest sweep (0.25/s, 7.5 z units) crosses the range once.
            let (lo, hi) = z.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &z| (lo.min(z), hi.max(z)));
            assert!(lo < -1.9 && hi > 1.9, "seed {seed}: {lo} .. {hi}");
        }
    }

    #[test]
    fn jumps_hold_levels_for_the_hold_times_and_change_in_one_step() {
        let z = codes(HandKind::Jumps, 3);
        let mut runs = vec![1usize];
        for w in z.windows(2) {
            if w[1] == w[0] {
                *runs.last_mut().unwrap() += 1;
            } else {
                runs.push(1);
            }
        }
        // Every run but the last (cut at the game's end) lasts 0.5 to 4 s.
        assert!(runs.len() >= 8, "{runs:?}");
        assert!(runs[..runs.len() - 1].iter().all(|&n| (25..=200).contains(&n)), "{runs:?}");
        let jumps: Vec<f64> = speeds(&z).into_iter().filter(|&s| s > 0.0).collect();
        assert!(jumps.iter().any(|&s| s * DT > 1.0), "no jump of more than one z unit: {jumps:?}");
    }

    #[test]
    fn hold_keeps_one_level_drawn_over_the_whole_range() {
        let levels: Vec<f64> = (0..200)
            .map(|s| codes(HandKind::Hold, s))
            .map(|z| {
                assert!(z.iter().all(|&v| v == z[0]));
                z[0]
            })
            .collect();
        assert!(levels.iter().all(|z| (-2.0..=2.0).contains(z)));
        assert!(levels.iter().filter(|z| z.abs() > 1.5).count() > 30, "too few levels near the ends");
    }

    #[test]
    fn hands_mix_holds_glides_and_sweeps_within_the_bounds() {
        let (mut still, mut moving) = (0, 0);
        for seed in 0..20 {
            let z = codes(HandKind::Hands, seed);
            assert!(z.iter().all(|z| (-2.0 - 1e-9..=2.0 + 1e-9).contains(z)), "seed {seed}");
            for s in speeds(&z) {
                if s == 0.0 {
                    still += 1;
                } else if s <= 2.0 + 1e-6 {
                    moving += 1;
                }
            }
        }
        let steps = 20 * 1499;
        // Holds, and moves at most as fast as the fastest sweep (all but the jumps into holds).
        assert!(still > steps / 6 && moving > steps / 3, "still {still}, moving {moving} of {steps}");
        assert!(still + moving > steps * 98 / 100);
    }

    #[test]
    fn the_same_seed_gives_the_same_hand_and_bad_settings_are_named() {
        for kind in HandKind::ALL {
            assert_eq!(codes(kind, 5), codes(kind, 5));
            assert_ne!(codes(kind, 5), codes(kind, 6));
        }
        let bad = HandPlayersConfig { sweep_speed: [0.0, 1.0], ..HandPlayersConfig::default() };
        assert!(bad.validate().unwrap_err().contains("sweep_speed"));
        let bad = HandPlayersConfig { z_range: [1.0, f64::NAN], ..HandPlayersConfig::default() };
        assert!(bad.validate().unwrap_err().contains("z_range"));
        assert!(HandPlayersConfig::default().validate().is_ok());
    }
}
