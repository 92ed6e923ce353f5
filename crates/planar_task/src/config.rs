//! The config struct every planar task declares ([`planar_config!`]): its tables are the same
//! but for the region's, which is named for the task (`[circle]`), so each task gets its own
//! struct from one definition.

/// Declares a planar task's TOML config `Config` (with `LoadedConfig`) whose region table is
/// `$region` of type `$Region` and whose `[expert]` is `$Expert` (with `validate()` and
/// `dataset(&region, arm, seed, hash)`), and implements `ArmSettings`, [`PlanarSettings`] and
/// `RunSettings` for it. The fields keep this order, which is the order a config is written in.
/// The declaring crate depends on `serde` (the derives name it). A macro, not a generic struct:
/// serde names a field by its Rust name, and a config keeps `#[serde(deny_unknown_fields)]`,
/// which cannot be combined with `flatten`.
///
/// [`PlanarSettings`]: crate::PlanarSettings
#[macro_export]
macro_rules! planar_config {
    ($region:ident: $Region:ty, expert: $Expert:ty $(,)?) => {
        /// The run's TOML: every setting of the run.
        #[derive(Debug, Clone, PartialEq, ::serde::Serialize, ::serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct Config {
            /// The task's name (the region's `NAME`).
            pub task: String,
            pub seed: u64,
            #[serde(default)]
            pub device: $crate::config::support::DeviceKind,
            /// Default output folder of the run.
            pub out: ::std::path::PathBuf,
            pub $region: $Region,
            pub teacher: $crate::TeacherRobot,
            pub expert: $Expert,
            pub teacher_training: $crate::config::support::VaeTrainingConfig,
            pub transfer: $crate::config::support::TransferConfig,
            pub pool: $crate::PoolConfig,
            pub eval: $crate::config::support::EvalConfig,
            /// Students by name: `[students.4r] links = [...]`.
            pub students: ::std::collections::BTreeMap<String, $crate::RobotConfig>,
            #[serde(default)]
            pub direct: $crate::config::support::DirectConfig,
            /// Steering for seconds (beyond the paper); absent: not measured.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub steering: Option<$crate::config::support::SteeringEval>,
            /// A second training phase for steering (beyond the paper); absent: the paper's TSL only.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub steering_training: Option<$crate::config::support::SteeringTraining>,
        }

        /// The run's config, read and checked.
        pub type LoadedConfig = $crate::config::support::Loaded<Config>;

        $crate::config::support::impl_arm_settings!(
            Config,
            /// For Fig. 9's latent map.
            fn records_latent_means(&self) -> bool {
                true
            }
        );

        impl $crate::PlanarSettings for Config {
            type Region = $Region;
            fn region(&self) -> &$Region {
                &self.$region
            }
            fn teacher(&self) -> &$crate::TeacherRobot {
                &self.teacher
            }
            fn students(&self) -> &::std::collections::BTreeMap<String, $crate::RobotConfig> {
                &self.students
            }
            fn pool(&self) -> &$crate::PoolConfig {
                &self.pool
            }
            fn validate_expert(&self) -> Result<(), String> {
                self.expert.validate()
            }
            fn expert_dataset(
                &self,
                arm: &$crate::config::support::Arm,
                seed: u64,
                config_hash: &str,
            ) -> Result<$crate::config::support::Dataset, $crate::config::support::ArmError> {
                self.expert.dataset(&self.$region, arm, seed, config_hash)
            }
        }

        impl $crate::config::support::RunSettings for Config {
            fn validate(&self) -> $crate::config::support::Result<()> {
                $crate::PlanarSettings::validate_planar(self)
            }

            fn header(&self) -> $crate::config::support::RunHeader<'_> {
                $crate::config::support::RunHeader { out: &self.out, seed: self.seed, device: self.device }
            }
        }
    };
}

/// The types and macros [`planar_config!`] names.
#[doc(hidden)]
pub mod support {
    pub use anyhow::Result;
    pub use tsl_arm_task::{SteeringTraining, impl_arm_settings};
    pub use tsl_envs::{Arm, ArmError, Dataset};
    pub use tsl_models::{DeviceKind, VaeTrainingConfig};
    pub use tsl_pipeline::settings::{Loaded, RunHeader, RunSettings};
    pub use tsl_transfer::{DirectConfig, EvalConfig, SteeringEval, TransferConfig};
}
