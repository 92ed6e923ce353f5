//! Expert datasets of (state, action) pairs with the metadata that says whose they are.

use std::path::Path;

use serde::{Deserialize, Serialize};
use tsl_artifacts::{ArtifactError, check_field, read_json, write_json_atomic};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetMeta {
    pub task: String,
    pub robot: String,
    pub links: Vec<f64>,
    pub dt: f64,
    pub seed: u64,
    pub trajectories: usize,
    /// Steps of every trajectory when they are all alike; 0 when `segments` gives each length.
    pub steps_per_trajectory: usize,
    pub state_dim: usize,
    pub action_dim: usize,
    pub config_hash: String,
    /// Lengths of trajectories of varying length, in order (e.g. one shot each); empty when
    /// all have `steps_per_trajectory` steps.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub segments: Vec<usize>,
    /// One number per segment saying what it is (e.g. the impact height of a shot).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub segment_labels: Vec<f64>,
}

impl DatasetMeta {
    /// Rows the dataset must hold.
    pub fn rows(&self) -> usize {
        if self.segments.is_empty() {
            self.trajectories * self.steps_per_trajectory
        } else {
            self.segments.iter().sum()
        }
    }
}

/// Row-major states `[len, state_dim]` and actions `[len, action_dim]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dataset {
    pub meta: DatasetMeta,
    pub states: Vec<f32>,
    pub actions: Vec<f32>,
}

impl Dataset {
    pub fn len(&self) -> usize {
        self.states.len() / self.meta.state_dim.max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn save(&self, path: &Path) -> Result<(), ArtifactError> {
        write_json_atomic(path, self)
    }

    /// Loads a dataset and checks it belongs to `robot` with `links` and is whole.
    pub fn load(path: &Path, robot: &str, links: &[f64]) -> Result<Self, ArtifactError> {
        let data: Dataset = read_json(path)?;
        check_field(path, "meta.robot", &data.meta.robot.as_str(), &robot)?;
        check_field(path, "meta.links", &data.meta.links.as_slice(), &links)?;
        if !data.meta.segments.is_empty() {
            check_field(path, "meta.segments (length)", &data.meta.segments.len(), &data.meta.trajectories)?;
        }
        if !data.meta.segment_labels.is_empty() {
            check_field(
                path,
                "meta.segment_labels (length)",
                &data.meta.segment_labels.len(),
                &data.meta.trajectories,
            )?;
        }
        let rows = data.meta.rows();
        check_field(path, "states (length)", &data.states.len(), &(rows * data.meta.state_dim))?;
        check_field(path, "actions (length)", &data.actions.len(), &(rows * data.meta.action_dim))?;
        if let Some(i) = data.states.iter().chain(&data.actions).position(|v| !v.is_finite()) {
            return Err(ArtifactError::invalid(path, "states/actions", format!("value {i} is not finite")));
        }
        Ok(data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn save_load_round_trip_and_robot_check() {
        let meta = DatasetMeta {
            task: "reach".into(),
            robot: "5r".into(),
            links: vec![0.2; 5],
            dt: 0.05,
            seed: 1,
            trajectories: 1,
            steps_per_trajectory: 2,
            state_dim: 5,
            action_dim: 5,
            config_hash: "x".into(),
            segments: Vec::new(),
            segment_labels: Vec::new(),
        };
        let data = Dataset { meta, states: (0..10).map(|v| v as f32).collect(), actions: vec![0.5; 10] };
        let path = std::env::temp_dir().join(format!("tsl-dataset-{}.json", std::process::id()));
        data.save(&path).unwrap();
        assert_eq!(Dataset::load(&path, "5r", &[0.2; 5]).unwrap(), data);
        let err = Dataset::load(&path, "4r", &[0.25; 4]).unwrap_err().to_string();
        assert!(err.contains("meta.robot") && err.contains(path.to_str().unwrap()), "{err}");
        let _ = std::fs::remove_file(path);
    }
}
