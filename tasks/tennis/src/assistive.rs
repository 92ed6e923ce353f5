//! What the assistive games are made of: a decoder as a controller ([`agent`]), the players
//! that choose its z (the [`scripted_players`] aim with what z does to the agent, [`z_curve`];
//! the [`hand_players`] move z as hands do), and seeded whole games with the z sweep
//! ([`seeded_games`]). `tsl eval` plays them (`stages::eval`); `people` keeps the games people
//! played.

pub mod agent;
pub mod hand_players;
pub mod scripted_players;
pub mod seeded_games;
pub mod z_curve;
