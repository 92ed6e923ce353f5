//! A simulated hand on a stick: code sequences z_t that change every step as a person steering
//! the assistive controller moves them (beyond the paper, whose Fig. 10 holds z still).
//!
//! Two patterns, one drawn per sequence:
//! - **a smoothed random walk**: the stick's velocity v follows an Ornstein-Uhlenbeck process
//!   with time constant `smoothing_s` and spread `max_speed / 2`, is capped at `max_speed`
//!   (z units per second, per sequence as a vector norm), and z integrates it;
//! - **held, then moved**: z is held for a number of steps drawn from `hold_steps`, then moved in
//!   a straight line at `max_speed` to a new code drawn from N(0, I), held again, and so on; a
//!   share `jump_share` of the moves are jumps, made in one step.
//!
//! Both start at a code drawn from N(0, I) and keep every coordinate within `z_limit` (a wall
//! stops the stick: the coordinate stays at the limit and its velocity is zeroed).

use serde::{Deserialize, Serialize};
use tsl_rng::Rng;

/// How the hand moves z; a config table may give only some of the fields (the others default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandConfig {
    /// Fastest z speed, z units per second (the teacher's codes spread about +-2).
    pub max_speed: f64,
    /// Time constant of the random walk's velocity, s.
    pub smoothing_s: f64,
    /// Share of the sequences that are held-then-moved; the rest are random walks.
    pub held_share: f64,
    /// Steps a held code stays, drawn uniformly from this range (inclusive).
    pub hold_steps: [usize; 2],
    /// Bound on every coordinate of z.
    pub z_limit: f64,
    /// Standard deviation of the codes the hand starts from and moves to. Training may widen it
    /// to reach the rare large codes a person can still hold (1: the teacher's prior N(0, I)).
    #[serde(skip_serializing_if = "is_prior")]
    pub code_std: f64,
    /// Share of the held-then-moved sequences' moves made in one step (a jump to the new code).
    #[serde(skip_serializing_if = "is_zero")]
    pub jump_share: f64,
}

/// Left out at its default, as `code_std`.
fn is_zero(share: &f64) -> bool {
    *share == 0.0
}

/// Left out of the serialised config at its default, so configs from before the field keep
/// their hash.
fn is_prior(code_std: &f64) -> bool {
    *code_std == 1.0
}

impl Default for HandConfig {
    fn default() -> Self {
        Self {
            max_speed: 2.0,
            smoothing_s: 0.25,
            held_share: 0.5,
            hold_steps: [5, 20],
            z_limit: 2.5,
            code_std: 1.0,
            jump_share: 0.0,
        }
    }
}

impl HandConfig {
    /// A description of the first thing wrong, naming the field.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn validate(&self) -> Result<(), String> {
        if !(self.max_speed > 0.0 && self.max_speed.is_finite()) {
            return Err("max_speed must be a positive number of z units per second".into());
        }
        if !(self.smoothing_s > 0.0 && self.smoothing_s.is_finite()) {
            return Err("smoothing_s must be a positive number of seconds".into());
        }
        if !(0.0..=1.0).contains(&self.held_share) {
            return Err("held_share must lie in [0, 1]".into());
        }
        if self.hold_steps[0] > self.hold_steps[1] {
            return Err("hold_steps must be [least, most]".into());
        }
        if !(self.z_limit > 0.0 && self.z_limit.is_finite()) {
            return Err("z_limit must be positive".into());
        }
        if !(self.code_std > 0.0 && self.code_std.is_finite()) {
            return Err("code_std must be positive".into());
        }
        if !(0.0..=1.0).contains(&self.jump_share) {
            return Err("jump_share must lie in [0, 1]".into());
        }
        Ok(())
    }

    /// `sequences` code sequences of `steps` steps each, as the decoders read them: block t
    /// (`[sequences, latent]`, row-major) is the code of step t. Control period `dt` seconds.
    pub fn codes(&self, sequences: usize, steps: usize, latent: usize, dt: f64, rng: &mut Rng) -> Vec<Vec<f32>> {
        let mut blocks = vec![Vec::with_capacity(sequences * latent); steps];
        for _ in 0..sequences {
            let held = rng.uniform(0.0, 1.0) < self.held_share;
            let sequence = if held { self.held(steps, latent, dt, rng) } else { self.walk(steps, latent, dt, rng) };
            for (block, z) in blocks.iter_mut().zip(&sequence) {
                block.extend(z.iter().map(|&v| v as f32));
            }
        }
        blocks
    }

    fn start(&self, latent: usize, rng: &mut Rng) -> Vec<f64> {
        (0..latent).map(|_| (self.code_std * rng.normal()).clamp(-self.z_limit, self.z_limit)).collect()
    }

    /// Moves `z` by `v dt`, stopping each coordinate at the limit (and its velocity with it).
    fn advance(&self, z: &mut [f64], v: &mut [f64], dt: f64) {
        for (z, v) in z.iter_mut().zip(v.iter_mut()) {
            *z += *v * dt;
            if z.abs() > self.z_limit {
                *z = z.clamp(-self.z_limit, self.z_limit);
                *v = 0.0;
            }
        }
    }

    fn walk(&self, steps: usize, latent: usize, dt: f64, rng: &mut Rng) -> Vec<Vec<f64>> {
        let keep = (-dt / self.smoothing_s).exp();
        let spread = 0.5 * self.max_speed * (1.0 - keep * keep).sqrt();
        let mut z = self.start(latent, rng);
        let mut v = vec![0.0; latent];
        let mut out = Vec::with_capacity(steps);
        for _ in 0..steps {
            out.push(z.clone());
            v.iter_mut().for_each(|v| *v = keep * *v + spread * rng.normal());
            let speed = v.iter().map(|v| v * v).sum::<f64>().sqrt();
            if speed > self.max_speed {
                v.iter_mut().for_each(|v| *v *= self.max_speed / speed);
            }
            self.advance(&mut z, &mut v, dt);
        }
        out
    }

    fn held(&self, steps: usize, latent: usize, dt: f64, rng: &mut Rng) -> Vec<Vec<f64>> {
        let mut z = self.start(latent, rng);
        let mut out = Vec::with_capacity(steps);
        while out.len() < steps {
            let hold = self.hold_steps[0] + rng.below(self.hold_steps[1] - self.hold_steps[0] + 1);
            out.extend(std::iter::repeat_n(z.clone(), hold.max(1)));
            let target = self.start(latent, rng);
            // Drawn only where jumps can happen, so hands without them keep their codes.
            let jump = self.jump_share > 0.0 && rng.uniform(0.0, 1.0) < self.jump_share;
            let reach = if jump { f64::INFINITY } else { self.max_speed * dt };
            loop {
                let gap: Vec<f64> = target.iter().zip(&z).map(|(t, z)| t - z).collect();
                let distance = gap.iter().map(|g| g * g).sum::<f64>().sqrt();
                if distance <= reach {
                    z = target;
                    break;
                }
                z.iter_mut().zip(&gap).for_each(|(z, g)| *z += g * reach / distance);
                out.push(z.clone());
            }
        }
        out.truncate(steps);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speeds(blocks: &[Vec<f32>], latent: usize, dt: f64) -> Vec<f64> {
        let n = blocks[0].len() / latent;
        let mut out = Vec::new();
        for w in blocks.windows(2) {
            for b in 0..n {
                let d: f64 = (0..latent).map(|i| f64::from(w[1][b * latent + i] - w[0][b * latent + i]).powi(2)).sum();
                out.push(d.sqrt() / dt);
            }
        }
        out
    }

    #[test]
    fn codes_move_every_step_within_the_speed_and_the_limit() {
        let hand = HandConfig { held_share: 0.0, ..HandConfig::default() };
        let blocks = hand.codes(200, 60, 2, 0.05, &mut Rng::seed_from(1));
        assert_eq!((blocks.len(), blocks[0].len()), (60, 400));
        let v = speeds(&blocks, 2, 0.05);
        let fastest = v.iter().copied().fold(0.0, f64::max);
        assert!(fastest <= 2.0 + 1e-4, "z moved at {fastest}/s");
        let moving = v.iter().filter(|&&s| s > 0.05).count() as f64 / v.len() as f64;
        assert!(moving > 0.9, "the walk stood still in {:.0} % of the steps", 100.0 * (1.0 - moving));
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        assert!((0.3..1.5).contains(&mean), "mean z speed {mean}/s");
        assert!(blocks.iter().flatten().all(|z| z.abs() <= 2.5));
    }

    #[test]
    fn held_codes_stay_then_move_at_full_speed() {
        let hand = HandConfig { held_share: 1.0, hold_steps: [5, 5], ..HandConfig::default() };
        let blocks = hand.codes(50, 60, 2, 0.05, &mut Rng::seed_from(2));
        let v = speeds(&blocks, 2, 0.05);
        // The first hold: 5 steps of the same code, so 4 still steps per sequence.
        let n = 50;
        assert!((0..4 * n).all(|i| v[i] == 0.0));
        // Otherwise still or at most at full speed; moving steps (but the last of each move) at it.
        assert!(v.iter().all(|&s| s <= 2.0 + 1e-4));
        let full = v.iter().filter(|&&s| (s - 2.0).abs() < 1e-3).count();
        assert!(full > v.len() / 4, "{full} of {} steps at full speed", v.len());
    }

    #[test]
    fn jumps_reach_the_next_code_in_one_step_and_only_their_share_does() {
        let hand = HandConfig { held_share: 1.0, hold_steps: [10, 10], jump_share: 0.5, ..HandConfig::default() };
        let blocks = hand.codes(200, 200, 1, 0.05, &mut Rng::seed_from(9));
        let v = speeds(&blocks, 1, 0.05);
        let (jumps, glides) =
            (v.iter().filter(|&&s| s > 2.0 + 1e-4).count(), v.iter().filter(|&&s| s > 0.0 && s <= 2.0 + 1e-4).count());
        assert!(jumps > 200, "{jumps} jumps");
        assert!(glides > jumps, "{glides} gliding steps against {jumps} jumps");
        let none = HandConfig { jump_share: 0.0, ..hand.clone() };
        assert!(
            speeds(&none.codes(200, 200, 1, 0.05, &mut Rng::seed_from(9)), 1, 0.05).iter().all(|&s| s <= 2.0 + 1e-4)
        );
        assert!(HandConfig { jump_share: 1.5, ..hand }.validate().unwrap_err().contains("jump_share"));
    }

    #[test]
    fn the_same_seed_gives_the_same_codes() {
        let hand = HandConfig::default();
        let a = hand.codes(10, 30, 2, 0.05, &mut Rng::seed_from(3));
        assert_eq!(a, hand.codes(10, 30, 2, 0.05, &mut Rng::seed_from(3)));
        assert_ne!(a, hand.codes(10, 30, 2, 0.05, &mut Rng::seed_from(4)));
    }

    #[test]
    fn code_std_scales_the_codes_held_and_the_config_omits_its_default() {
        let std_of_first = |code_std: f64| {
            let hand = HandConfig { held_share: 1.0, z_limit: 10.0, code_std, ..HandConfig::default() };
            let first = &hand.codes(4000, 1, 2, 0.05, &mut Rng::seed_from(5))[0];
            (first.iter().map(|&z| f64::from(z).powi(2)).sum::<f64>() / first.len() as f64).sqrt()
        };
        let (prior, wide) = (std_of_first(1.0), std_of_first(1.3));
        assert!((prior - 1.0).abs() < 0.03 && (wide - 1.3).abs() < 0.04, "std {prior} and {wide}");
        let text = |hand: &HandConfig| serde_json::to_string(hand).unwrap();
        assert!(!text(&HandConfig::default()).contains("code_std"));
        assert!(text(&HandConfig { code_std: 1.3, ..HandConfig::default() }).contains("code_std"));
        assert!(HandConfig { code_std: 0.0, ..HandConfig::default() }.validate().unwrap_err().contains("code_std"));
    }
}
