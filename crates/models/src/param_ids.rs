//! Parameter ids across a checkpoint: Burn's optimiser keys each parameter's state (Adam's
//! moments) by its `ParamId`, which is random per construction, and SafeTensors weights do not
//! carry it. A resumed model is built fresh and then loaded, so its ids are new; saving the ids in
//! visit order ([`param_ids`]) and giving them back to the loaded model ([`with_param_ids`]) lets a
//! saved optimiser state ([`Trainer::state_bytes`](crate::Trainer::state_bytes)) find its
//! parameters again.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use burn::tensor::Tensor;

use crate::ModelError;

/// The ids of `module`'s float parameters in visit order (the order `Module::map` sees them).
pub fn param_ids<M: Module>(module: &M) -> Vec<u64> {
    struct Collect(Vec<u64>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.push(param.id.val());
        }
    }
    let mut collect = Collect(Vec::new());
    module.visit(&mut collect);
    collect.0
}

/// `module` with its float parameters re-identified as `ids` (as [`param_ids`] returned them for
/// a module of the same architecture); values, save/load mappers and trainability are kept.
/// Errors when the number of ids is not the number of float parameters.
pub fn with_param_ids<M: Module>(module: M, ids: &[u64]) -> Result<M, ModelError> {
    let count = param_ids(&module).len();
    if count != ids.len() {
        return Err(ModelError::Tensor(format!(
            "{} parameter ids for a module with {count} float parameters",
            ids.len()
        )));
    }
    struct Assign<'a>(std::slice::Iter<'a, u64>);
    impl ModuleMapper for Assign<'_> {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let (id, value, mapper) = param.consume();
            let id = self.0.next().map_or(id, |&saved| ParamId::from(saved));
            Param::from_mapped_value(id, value, mapper)
        }
    }
    Ok(module.map(&mut Assign(ids.iter())))
}

#[cfg(test)]
mod tests {
    use burn::tensor::Device;

    use super::*;
    use crate::{DeviceKind, Mlp, MlpShape, OptimConfig, Trainer, load_weights, matrix, save_weights};

    fn device() -> Device {
        DeviceKind::Ndarray.device().unwrap().autodiff()
    }

    fn optim() -> OptimConfig {
        OptimConfig { lr: 1e-2, weight_decay: 1e-3, lr_final_ratio: 1.0, grad_clip_norm: Some(1.0), threads: 1 }
    }

    /// A fixed regression loss: the same inputs and targets at every step.
    fn loss(model: &Mlp, device: &Device) -> Tensor<1> {
        let xs: Vec<f32> = (0..24).map(|i| (i as f32 * 0.37).sin()).collect();
        let ys: Vec<f32> = (0..16).map(|i| (i as f32 * 0.91).cos()).collect();
        let out = model.forward(matrix(xs, 8, 3, device));
        (out - matrix(ys, 8, 2, device)).square().mean()
    }

    fn flat(model: &Mlp) -> Vec<f32> {
        model.export().into_iter().flat_map(|(w, b)| w.into_iter().chain(b)).collect()
    }

    fn max_diff(a: &[f32], b: &[f32]) -> f32 {
        assert_eq!(a.len(), b.len());
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
    }

    #[test]
    fn a_restored_trainer_steps_exactly_like_the_original() {
        let device = device();
        device.seed(7);
        let shape = MlpShape::new(3, &[16, 16], 2);
        let (lr, mut trainer) = (optim().lr, Trainer::new(&optim()));
        let mut model = Mlp::new(&shape, &device);
        for _ in 0..3 {
            let l = loss(&model, &device);
            model = trainer.step(model, l, lr);
        }

        // Save weights, ids and optimiser state.
        let dir = std::env::temp_dir().join(format!("tsl-param-ids-{}", std::process::id()));
        let meta = dir.join("mlp.json");
        let (file, hash) = save_weights(&model, &meta).unwrap();
        let ids = param_ids(&model);
        let state = trainer.state_bytes().unwrap();
        assert_eq!(ids.len(), 6, "three layers of weight and bias");

        // A fresh model has new ids; loading the weights alone keeps them.
        let fresh = load_weights(Mlp::new(&shape, &device), &meta, &file, &hash).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert!(param_ids(&fresh).iter().all(|id| !ids.contains(id)), "fresh ids collide");
        assert_eq!(flat(&fresh), flat(&model));
        let restored = with_param_ids(fresh, &ids).unwrap();
        assert_eq!(param_ids(&restored), ids);
        assert_eq!(flat(&restored), flat(&model));
        let mut restored_trainer = Trainer::new(&optim());
        restored_trainer.load_state(state).unwrap();

        // One more step on both, and on the restored model with a fresh Adam.
        let mut fresh_trainer = Trainer::new(&optim());
        let afresh = fresh_trainer.step(restored.clone(), loss(&restored, &device), lr);
        let l = loss(&restored, &device);
        let restored = restored_trainer.step(restored, l, lr);
        let l = loss(&model, &device);
        let model = trainer.step(model, l, lr);

        let (want, got) = (flat(&model), flat(&restored));
        assert!(max_diff(&want, &got) <= 1e-6, "restored step differs by {}", max_diff(&want, &got));
        // Without the state Adam starts from zero moments and the step is visibly different.
        let off = max_diff(&want, &flat(&afresh));
        assert!(off > 1e-4, "a fresh Adam stepped the same ({off}): the test shows nothing");
    }

    #[test]
    fn a_wrong_number_of_ids_is_refused() {
        let device = device();
        let model = Mlp::new(&MlpShape::new(2, &[4], 1), &device);
        let ids = param_ids(&model);
        assert!(with_param_ids(model.clone(), &ids[1..]).is_err());
        assert!(with_param_ids(model, &[ids.clone(), vec![1]].concat()).is_err());
    }
}
