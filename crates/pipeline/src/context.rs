//! What every stage of every task gets: the run's config, folder, device, seed and progress bars.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result, bail};
use burn::tensor::Device;
use serde::{Serialize, de::DeserializeOwned};
use tsl_models::DeviceKind;

use crate::layout::RunDir;
use crate::progress::Bars;
use crate::settings::{Loaded, RunSettings};

/// Everything a stage needs: the task's config, the run folder, the device and the seed.
pub struct Context<C> {
    pub config: Loaded<C>,
    pub dir: RunDir,
    pub device_kind: DeviceKind,
    pub seed: u64,
    pub bars: Bars,
}

impl<C: RunSettings> Context<C> {
    /// `out`, `seed` and `device` override the config's when given.
    pub fn new(config: Loaded<C>, out: Option<&Path>, seed: Option<u64>, device: Option<DeviceKind>) -> Self {
        let header = config.config.header();
        let dir = RunDir::new(out.unwrap_or(header.out));
        let seed = seed.unwrap_or(header.seed);
        let device_kind = device.unwrap_or(header.device);
        Self { config, dir, device_kind, seed, bars: Bars::new() }
    }

    /// The task's settings, as the config file gave them.
    pub fn settings(&self) -> &C {
        &self.config.config
    }

    pub fn device(&self) -> Result<Device> {
        Ok(self.device_kind.device()?)
    }

    /// An independent seed per stage and robot, fixed by the run's seed.
    pub fn seed_for(&self, what: &str) -> u64 {
        tsl_rng::Rng::seed_from(self.seed ^ tsl_artifacts::fnv1a(what.as_bytes())).next_u64()
    }

    pub fn save_record<T: Serialize>(&self, stage: &str, record: &T) -> Result<()> {
        Ok(tsl_artifacts::write_json_atomic(&self.dir.record(stage), record)?)
    }

    pub fn load_record<T: DeserializeOwned>(&self, stage: &str, hint: &str) -> Result<T> {
        let path = self.dir.record(stage);
        tsl_artifacts::read_json(&path).with_context(|| format!("run `tsl {hint}` first"))
    }
}

/// Seconds since `start`.
pub fn seconds(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// A clear error for a missing input file, naming the command that makes it.
pub fn require(path: &Path, command: &str) -> Result<()> {
    if !path.exists() {
        bail!("{}: missing; run `tsl {command}` first (with the same --out)", path.display());
    }
    Ok(())
}
