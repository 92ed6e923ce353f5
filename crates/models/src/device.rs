//! Choosing the compute device by name, so configs and `--device` select the backend at run time.

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

/// The backends this build knows. `ndarray` is the default the project was asked for; `flex` is
/// Burn's newer pure-Rust CPU backend (faster here); the GPU ones need a cargo feature.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum DeviceKind {
    #[default]
    Ndarray,
    Flex,
    Wgpu,
    Cuda,
}

impl DeviceKind {
    pub const NAMES: [&'static str; 4] = ["ndarray", "flex", "wgpu", "cuda"];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The plain (inference) device; call `.autodiff()` on it for training.
    pub fn device(self) -> Result<Device, crate::ModelError> {
        match self {
            #[allow(deprecated)] // burn 0.22 marks ndarray deprecated; it is still the asked-for default
            DeviceKind::Ndarray => Ok(Device::ndarray()),
            DeviceKind::Flex => Ok(Device::flex()),
            #[cfg(feature = "wgpu")]
            DeviceKind::Wgpu => Ok(Device::wgpu(Default::default())),
            #[cfg(feature = "cuda")]
            DeviceKind::Cuda => Ok(Device::cuda(0)),
            #[allow(unreachable_patterns)]
            other => Err(crate::ModelError::DeviceUnavailable(other.name())),
        }
    }
}

impl std::str::FromStr for DeviceKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "ndarray" => Ok(Self::Ndarray),
            "flex" => Ok(Self::Flex),
            "wgpu" => Ok(Self::Wgpu),
            "cuda" => Ok(Self::Cuda),
            _ => Err(format!("unknown device `{s}` (expected one of {})", Self::NAMES.join(", "))),
        }
    }
}

impl std::fmt::Display for DeviceKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A model made by `init` with its weights drawn from `seed`: Burn's random stream is one per
/// process, seeded on the device, so this is the seed's model as long as nothing else in the
/// process draws meanwhile (`tsl run` trains its students in processes of their own for that).
pub fn seeded<T>(device: &Device, seed: u64, init: impl FnOnce() -> T) -> T {
    device.seed(seed);
    init()
}
