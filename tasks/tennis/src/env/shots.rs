//! The expert's dataset is made of shots: the steps of a game from one wall impact (or the
//! serve) to the next, labelled by where that next impact lands. Keeping as many shots in every
//! impact-height bin balances the data over impact points, as the paper does.

use tsl_rng::Rng;

use super::RecordedStep;

/// The steps leading to one wall impact.
#[derive(Debug, Clone, PartialEq)]
pub struct Shot {
    /// Height of the impact the shot ends with.
    pub impact: f64,
    /// The game's target height.
    pub target: f64,
    /// Row-major observations `[len, obs_dim]` and actions `[len, action_dim]`.
    pub obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub len: usize,
}

/// Cuts a recorded game into shots; the steps after the last impact (the ball lost or the time
/// up) belong to no shot and are dropped.
pub fn split_shots(game: &[RecordedStep]) -> Vec<Shot> {
    let mut shots = Vec::new();
    let mut start = 0;
    for (i, step) in game.iter().enumerate() {
        if let Some(impact) = step.wall_contact {
            let part = &game[start..=i];
            shots.push(Shot {
                impact,
                target: step.after.target,
                obs: part.iter().flat_map(|s| s.obs.iter().copied()).collect(),
                actions: part.iter().flat_map(|s| s.action.iter().copied()).collect(),
                len: part.len(),
            });
            start = i + 1;
        }
    }
    shots
}

/// The bin of `height` among `bins` equal bins over `[lo, hi]`, or `None` outside.
pub fn height_bin(height: f64, bins: usize, [lo, hi]: [f64; 2]) -> Option<usize> {
    if !(lo..=hi).contains(&height) || bins == 0 {
        return None;
    }
    let width = (hi - lo) / bins as f64;
    Some((((height - lo) / width.max(f64::MIN_POSITIVE)) as usize).min(bins - 1))
}

/// Shots counted per bin before balancing, and the balanced selection.
#[derive(Debug, Clone, PartialEq)]
pub struct Balanced {
    pub counts: Vec<usize>,
    /// Shots whose impact fell outside the range.
    pub outside: usize,
    /// Shots kept per bin (the smallest bin's count).
    pub per_bin: usize,
    pub shots: Vec<Shot>,
}

/// Keeps the same number of shots (the fullest possible: the smallest bin's count) in each of
/// `bins` impact-height bins over `range`, drawn at random with `rng`.
pub fn balance_shots(shots: Vec<Shot>, bins: usize, range: [f64; 2], rng: &mut Rng) -> Balanced {
    let mut by_bin: Vec<Vec<Shot>> = (0..bins).map(|_| Vec::new()).collect();
    let mut outside = 0;
    for shot in shots {
        match height_bin(shot.impact, bins, range) {
            Some(b) => by_bin[b].push(shot),
            None => outside += 1,
        }
    }
    let counts: Vec<usize> = by_bin.iter().map(Vec::len).collect();
    let per_bin = counts.iter().copied().min().unwrap_or(0);
    let mut kept = Vec::with_capacity(per_bin * bins);
    for mut bin in by_bin {
        rng.shuffle(&mut bin);
        kept.extend(bin.into_iter().take(per_bin));
    }
    Balanced { counts, outside, per_bin, shots: kept }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::TennisState;

    fn step(i: usize, wall: Option<f64>) -> RecordedStep {
        let after = TennisState {
            q: vec![0.0; 2],
            ball: [0.0; 2],
            ball_velocity: [0.0; 2],
            target: 0.7,
            steps: i + 1,
            bounces: 0,
        };
        RecordedStep {
            obs: vec![i as f32; 7],
            action: vec![-(i as f32); 2],
            after,
            wall_contact: wall,
            bat_contact: false,
            bat_strike: None,
        }
    }

    #[test]
    fn a_game_splits_at_its_impacts_and_drops_the_tail() {
        let game: Vec<_> =
            (0..10).map(|i| step(i, [(3, 0.5), (7, 1.1)].iter().find(|c| c.0 == i).map(|c| c.1))).collect();
        let shots = split_shots(&game);
        assert_eq!(shots.iter().map(|s| (s.len, s.impact)).collect::<Vec<_>>(), [(4, 0.5), (4, 1.1)]);
        assert_eq!(shots[1].obs.len(), 4 * 7);
        assert_eq!(shots[1].obs[0], 4.0);
        assert_eq!(shots[1].actions[2 * 3], -7.0);
        assert_eq!(shots[0].target, 0.7);
    }

    #[test]
    fn balancing_keeps_the_smallest_bin_count_in_every_bin() {
        assert_eq!(height_bin(0.4, 5, [0.4, 1.4]), Some(0));
        assert_eq!(height_bin(1.4, 5, [0.4, 1.4]), Some(4));
        assert_eq!(height_bin(0.61, 5, [0.4, 1.4]), Some(1));
        assert_eq!(height_bin(1.5, 5, [0.4, 1.4]), None);
        let shot = |impact| Shot { impact, target: 0.0, obs: vec![], actions: vec![], len: 1 };
        // Bins of [0, 1] by 0.5: five low shots, two high ones, one outside.
        let shots = [0.1, 0.2, 0.3, 0.4, 0.45, 0.8, 0.9, 2.0].map(shot).to_vec();
        let b = balance_shots(shots, 2, [0.0, 1.0], &mut Rng::seed_from(1));
        assert_eq!((b.counts.clone(), b.outside, b.per_bin), (vec![5, 2], 1, 2));
        let low = b.shots.iter().filter(|s| s.impact < 0.5).count();
        assert_eq!((b.shots.len(), low), (4, 2));
    }
}
