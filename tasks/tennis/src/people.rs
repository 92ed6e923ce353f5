//! The Tennis games people played (`tsl play --games N --player NAME`), kept per person in
//! `people/NAME.json` and counted by `tsl eval` as player rows beside the scripted players.
//!
//! A person plays one game at a time from the serves of the `play` seed, not the evaluation's
//! batch of serves, so their rows compare with the scripted players' over the same distribution
//! of serves and targets, not game by game. Games played with models of another config (its hash
//! differs) are kept in the file but not counted.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use serde::{Deserialize, Serialize};
use tsl_pipeline::settings::RunSettings;

use crate::config::TennisRun;
use crate::live::LiveGame;
use crate::paths::TennisPaths;
use crate::records::Context;

/// Everything one person played.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonFile {
    pub player: String,
    pub games: Vec<PersonGame>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PersonGame {
    #[serde(flatten)]
    pub game: LiveGame,
    /// What gave z: `keyboard` (a person), `script` or `replay`.
    pub driver: String,
    /// The config the agent's models were trained with.
    pub config_hash: String,
}

/// A person's name as a player: letters, digits, `-` and `_`.
pub fn check_player(name: &str) -> Result<()> {
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        bail!("--player {name:?}: use letters, digits, `-` and `_` only");
    }
    Ok(())
}

/// The player key of a person in the records: `person NAME`.
pub fn player_key(name: &str) -> String {
    format!("person {name}")
}

/// Adds `games` to the file of `player` (created if new); returns its path.
pub fn save_games(ctx: &Context, player: &str, games: &[LiveGame], driver: &str) -> Result<PathBuf> {
    check_player(player)?;
    let path = ctx.dir.person(player);
    let mut file = if path.exists() {
        tsl_artifacts::read_json::<PersonFile>(&path)?
    } else {
        PersonFile { player: player.to_string(), games: Vec::new() }
    };
    if file.player != player {
        bail!("{}: field `player`: the file is {:?}'s, not {player:?}'s", path.display(), file.player);
    }
    file.games.extend(games.iter().map(|g| PersonGame {
        game: g.clone(),
        driver: driver.to_string(),
        config_hash: models_hash(ctx),
    }));
    tsl_artifacts::write_json_atomic(&path, &file)?;
    Ok(path)
}

/// Every person's file of the run, by name.
pub fn load_all(ctx: &Context) -> Result<BTreeMap<String, PersonFile>> {
    let dir = ctx.dir.people();
    let mut out = BTreeMap::new();
    if !dir.exists() {
        return Ok(out);
    }
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("{}: reading the folder", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    for path in paths {
        let file: PersonFile = tsl_artifacts::read_json(&path)?;
        out.insert(file.player.clone(), file);
    }
    Ok(out)
}

/// A person's row of `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PersonRow {
    /// Counted games per agent, and their mean wall contacts.
    pub games: BTreeMap<String, usize>,
    pub mean_bounces: BTreeMap<String, f64>,
    /// What gave z in the counted games.
    pub drivers: Vec<String>,
    /// Games of agents this config does not have, or played with another config's models.
    pub not_counted: usize,
}

/// Wall contacts per counted game, by agent, and the person's row.
pub fn counted(ctx: &Context, file: &PersonFile, agents: &[String]) -> (BTreeMap<String, Vec<usize>>, PersonRow) {
    let hash = models_hash(ctx);
    let mut bounces: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut drivers = Vec::new();
    let mut not_counted = 0;
    for g in &file.games {
        if g.config_hash != hash || !agents.contains(&g.game.agent) {
            not_counted += 1;
            continue;
        }
        bounces.entry(g.game.agent.clone()).or_default().push(g.game.bounces);
        if !drivers.contains(&g.driver) {
            drivers.push(g.driver.clone());
        }
    }
    let row = PersonRow {
        games: bounces.iter().map(|(a, b)| (a.clone(), b.len())).collect(),
        mean_bounces: bounces
            .iter()
            .map(|(a, b)| (a.clone(), b.iter().map(|&v| v as f64).sum::<f64>() / b.len() as f64))
            .collect(),
        drivers,
        not_counted,
    };
    (bounces, row)
}

/// The hash a person's games are counted under: the config's, with `[boost]` left out (it uses the
/// agents people play, it does not make them), so adding or tuning it keeps the games counted. A
/// config without `[boost]` hashes as it did before the table existed.
pub(crate) fn models_hash(ctx: &Context) -> String {
    let config = TennisRun { boost: None, ..ctx.settings().clone() };
    tsl_artifacts::content_hash(config.fingerprint().as_bytes())
}
