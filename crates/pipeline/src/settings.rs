//! What every task's run config shares: the run-wide keys, the checks, and the TOML reading that
//! refuses unknown or ill-typed keys in one line naming the file, the line and the key.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;
use serde::de::DeserializeOwned;
use tsl_models::DeviceKind;

/// What every task's run config offers the stages.
pub trait RunSettings: Serialize + DeserializeOwned {
    /// Checks what types cannot; the message names the table and field.
    fn validate(&self) -> Result<()>;
    /// The keys every run config starts with.
    fn header(&self) -> RunHeader<'_>;
    /// The text the config's hash is taken of: its JSON, with settings that change only the speed
    /// (never a number) at fixed values, so that changing them keeps every model and game.
    fn fingerprint(&self) -> String {
        serde_json::to_string(self).expect("a run config serialises")
    }
}

/// The run-wide keys of a config: output folder, seed and backend.
pub struct RunHeader<'a> {
    pub out: &'a Path,
    pub seed: u64,
    pub device: DeviceKind,
}

/// A parsed config with where it came from and its fingerprint.
#[derive(Debug, Clone)]
pub struct Loaded<T> {
    pub config: T,
    pub path: PathBuf,
    /// Hash of the parsed config (so comments and formatting do not change it).
    pub hash: String,
}

impl<T: RunSettings> Loaded<T> {
    pub fn load(path: &Path) -> Result<Self> {
        Self::parse(&read_config(path)?, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let config: T = parse_toml(text, path)?;
        config.validate().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let hash = tsl_artifacts::content_hash(config.fingerprint().as_bytes());
        Ok(Self { config, path: path.to_path_buf(), hash })
    }
}

pub fn read_config(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("{}: cannot read the config", path.display()))
}

/// Deserialises with the key path in the error: `file:line: key.path: message`.
pub fn parse_toml<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T> {
    let line_of =
        |span: Option<std::ops::Range<usize>>| span.map(|s| text[..s.start.min(text.len())].lines().count().max(1));
    let deserializer = toml::Deserializer::parse(text).map_err(|e| {
        let line = line_of(e.span()).map(|l| format!(":{l}")).unwrap_or_default();
        anyhow::anyhow!("{}{line}: {}", path.display(), e.message().trim())
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        let line = line_of(inner.span()).map(|l| format!(":{l}")).unwrap_or_default();
        let key = if key == "." { String::new() } else { format!(" `{key}`:") };
        anyhow::anyhow!("{}{line}:{key} {}", path.display(), inner.message().trim())
    })
}
