//! Choosing the compute device by name, so configs and `--device` select the backend at run time.

use burn::backend::DispatchDevice;
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};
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
            DeviceKind::Wgpu => wgpu_device(),
            #[cfg(feature = "cuda")]
            DeviceKind::Cuda => cuda_device(),
            #[allow(unreachable_patterns)]
            other => Err(crate::ModelError::DeviceUnavailable(other.name())),
        }
    }
}

/// The wgpu device, started once per process: Burn's runtime refuses a second start, and a
/// machine without an adapter gets wgpu's reason as an error here instead of a panic at the
/// first tensor.
#[cfg(feature = "wgpu")]
fn wgpu_device() -> Result<Device, crate::ModelError> {
    static STARTED: std::sync::OnceLock<Result<Device, String>> = std::sync::OnceLock::new();
    let started = STARTED.get_or_init(|| Device::wgpu_options().init().map_err(|e| e.to_string()));
    started.clone().map_err(|reason| crate::ModelError::DeviceStart { device: "wgpu", reason })
}

/// The first CUDA device, probed with one tiny tensor: Burn starts CUDA lazily and panics at the
/// first operation when there is no driver or GPU, so the probe turns that into an error.
#[cfg(feature = "cuda")]
fn cuda_device() -> Result<Device, crate::ModelError> {
    static STARTED: std::sync::OnceLock<Result<Device, String>> = std::sync::OnceLock::new();
    let started = STARTED.get_or_init(|| {
        let device = Device::cuda(0);
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let probe =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| Tensor::<1>::zeros([1], &device).into_data()));
        std::panic::set_hook(hook);
        probe.map(|_| device).map_err(|panic| {
            let text =
                panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()));
            text.unwrap_or_else(|| "the CUDA runtime panicked at start".into()).lines().next().unwrap_or("").to_string()
        })
    });
    started.clone().map_err(|reason| crate::ModelError::DeviceStart { device: "cuda", reason })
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

/// A model made by `init` on the device it is given, with its weights drawn from `seed`: Burn's
/// random stream is one per process, seeded on the device, so this is the seed's model as long as
/// nothing else in the process draws meanwhile (`tsl run` trains its students in processes of
/// their own for that).
///
/// On the CPU backends the weights are drawn on `device` itself, lazily at first use as Burn
/// does. On a GPU backend they are drawn on Flex instead, every parameter at once in declaration
/// order (the order a forward reads them), and forked onto `device`: a seed then gives the same
/// initial weights on every device, so two devices' runs differ only by their floats, which is
/// what the GPU checks of the tests compare.
pub fn seeded<M: Module>(device: &Device, seed: u64, init: impl FnOnce(&Device) -> M) -> M {
    if is_cpu(device.as_dispatch()) {
        device.seed(seed);
        return init(device);
    }
    let host = if matches!(device.as_dispatch(), DispatchDevice::Autodiff(_)) {
        Device::flex().autodiff()
    } else {
        Device::flex()
    };
    drawn_now(&host, seed, init).fork(device)
}

/// `init`'s model with every parameter drawn now, on `device`, in declaration order.
pub(crate) fn drawn_now<M: Module>(device: &Device, seed: u64, init: impl FnOnce(&Device) -> M) -> M {
    device.seed(seed);
    let model = init(device);
    model.visit(&mut DrawNow);
    model
}

/// Reads every float parameter, which makes a lazy one draw its values.
struct DrawNow;

impl ModuleVisitor for DrawNow {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// Whether `device` is one of the CPU backends (with or without autodiff).
pub(crate) fn is_cpu(device: &DispatchDevice) -> bool {
    match device {
        DispatchDevice::Flex(_) | DispatchDevice::NdArray(_) => true,
        DispatchDevice::Autodiff(inner) => is_cpu(inner),
        #[allow(unreachable_patterns)]
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ConditionalVae, CvaeShape};

    /// Every float parameter's values, in visiting order.
    #[derive(Default)]
    struct Values(Vec<f32>);

    impl ModuleVisitor for Values {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.extend(param.val().into_data().try_into_vec::<f32>().unwrap());
        }
    }

    fn values(model: &impl Module) -> Vec<f32> {
        let mut values = Values::default();
        model.visit(&mut values);
        values.0
    }

    /// The GPU path's draw (every parameter at once, in declaration order) gives the weights
    /// that Burn's lazy draw at the first forward gives on the CPU: the path GPU runs take starts
    /// them from the CPU's initial weights, so the two can be compared.
    #[test]
    fn drawing_every_parameter_now_matches_the_lazy_draw_of_a_forward() {
        let shape = CvaeShape {
            state_dim: 3,
            action_dim: 2,
            latent_dim: 2,
            encoder_hidden: 8,
            head_hidden: 6,
            decoder_hidden: vec![7, 5],
        };
        for device in [Device::flex().autodiff(), Device::flex()] {
            let lazy = seeded(&device, 11, |device| ConditionalVae::new(&shape, device));
            let (state, action) = (Tensor::<2>::zeros([4, 3], &device), Tensor::<2>::zeros([4, 2], &device));
            let _ = lazy.forward(state, action, Tensor::<2>::zeros([4, 2], &device));
            let now = drawn_now(&device, 11, |device| ConditionalVae::new(&shape, device));
            let other_seed = drawn_now(&device, 12, |device| ConditionalVae::new(&shape, device));
            assert_eq!(values(&lazy), values(&now));
            assert_ne!(values(&now), values(&other_seed));
        }
    }
}
