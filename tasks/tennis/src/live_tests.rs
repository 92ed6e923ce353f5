//! The Tennis scene live: games that end are kept, a reset abandons the game in play.

use tsl_assist::LiveInput;
use tsl_kinematics::PlanarChain;

use crate::assistive::agent::{DecoderAgent, test_decoder as decoder};
use crate::env::{TennisConfig, TennisEnv};
use crate::live::{TennisLive, TennisSeat};

fn step(z: &[f64]) -> LiveInput {
    LiveInput::Step { z: z.to_vec() }
}

fn seat(name: &str, seed: u64) -> TennisSeat {
    let config = TennisConfig { max_steps: 60, ..TennisConfig::default() };
    let env = TennisEnv::new(PlanarChain::new(vec![0.25; 4]).unwrap(), config, 1).unwrap();
    let agent = DecoderAgent::new(decoder(seed, 1 + DecoderAgent::state_dim(4), 4), 4).unwrap();
    TennisSeat::new(name, agent, env).unwrap()
}

#[test]
fn tennis_games_that_end_are_kept_and_resets_abandon_the_game_in_play() {
    let mut scene = TennisLive::new(vec![seat("teacher aim", 3), seat("other", 4)], "teacher aim", 5).unwrap();
    assert_eq!(scene.dt(), 0.02);
    let mut steps = 0;
    while scene.finished().len() < 2 {
        scene.apply(&step(&[0.2])).unwrap();
        steps += 1;
        assert!(steps <= 120, "games end at the 60-step limit at the latest");
    }
    let games = scene.finished();
    assert_eq!(games.iter().map(|g| g.steps).sum::<usize>(), steps);
    for g in games {
        assert_eq!(g.bounces, g.impacts.len());
        assert_eq!(g.agent, "teacher aim");
        assert!(g.steps <= 60 && (g.truncated == (g.steps == 60)));
    }
    assert_eq!(scene.abandoned(), 0);
    scene.apply(&step(&[0.2])).unwrap();
    scene.apply(&LiveInput::Reset).unwrap();
    assert_eq!((scene.abandoned(), scene.state().game.steps), (1, 0));
    scene.apply(&LiveInput::Switch { agent: "other".into() }).unwrap();
    assert_eq!(scene.abandoned(), 1, "a game with no step yet is not abandoned");
    assert_eq!(scene.state().agent, "other");
}
