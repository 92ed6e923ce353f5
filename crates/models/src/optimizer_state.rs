//! Adam's saved state with its parameters named by their place, not by their id.
//!
//! Burn keys each parameter's optimiser state by its `ParamId`, which Burn draws from the OS at
//! every construction, and lays the burnpack's tensor data out in hash-map order: the same state
//! gave different bytes run after run. [`by_place`] renames every entry `ID.rest` to `K.rest`
//! (and the metadata's `ID -> module path` keys to `K`), K the parameter's place in the model's
//! visit order, and writes the entries in name order;
//! [`by_id`] gives a freshly built model's ids back before Burn reads the state. (Giving the
//! model ids drawn from the seed instead would change the order in which Burn initialises its
//! lazy parameters, and with it the whole training.)

use burn::store::burn_pack::{Bytes, Reader, Tensor, Writer};

use crate::ModelError;

fn error(e: impl std::fmt::Display) -> ModelError {
    ModelError::Tensor(format!("optimiser state: {e}"))
}

/// Renames the entries of burnpack `bytes` by `rename` (of the number before the first dot, and
/// of each tensor's `param_id`) and writes them in name order.
fn renamed(bytes: Vec<u8>, rename: impl Fn(u64) -> Result<u64, ModelError>) -> Result<Vec<u8>, ModelError> {
    let reader = Reader::from_bytes(Bytes::from_bytes_vec(bytes)).map_err(error)?;
    let metadata = reader.metadata().clone();
    let scalars = reader.scalars().clone();
    let rename_name = |name: &str| -> Result<String, ModelError> {
        let (id, rest) = name.split_once('.').ok_or_else(|| error(format!("entry `{name}` names no parameter")))?;
        let id: u64 = id.parse().map_err(|_| error(format!("entry `{name}` names no parameter")))?;
        Ok(format!("{}.{rest}", rename(id)?))
    };
    let mut tensors = Vec::new();
    for tensor in reader.into_tensors().map_err(error)? {
        let (name, dtype, shape, param_id, data) = tensor.into_parts().map_err(error)?;
        let param_id = param_id.map(&rename).transpose()?;
        tensors.push(Tensor::new(rename_name(&name)?, dtype, shape, param_id, data));
    }
    tensors.sort_by(|a, b| a.name.cmp(&b.name));
    let mut writer = Writer::new(tensors);
    // The metadata maps each parameter's id to its path in the module.
    for (key, value) in &metadata {
        let key = match key.parse::<u64>() {
            Ok(id) => rename(id)?.to_string(),
            Err(_) => key.clone(),
        };
        writer = writer.with_metadata(&key, value);
    }
    for (key, value) in scalars {
        let key =
            if key.split_once('.').is_some_and(|(id, _)| id.parse::<u64>().is_ok()) { rename_name(&key)? } else { key };
        writer = writer.with_scalar(&key, value);
    }
    Ok(writer.into_bytes().map_err(error)?.to_vec())
}

/// The state keyed by `ids` (a model's parameter ids in visit order) renamed to places 0, 1, ...
pub(crate) fn by_place(bytes: Vec<u8>, ids: &[u64]) -> Result<Vec<u8>, ModelError> {
    renamed(bytes, |id| {
        ids.iter()
            .position(|&x| x == id)
            .map(|k| k as u64)
            .ok_or_else(|| error(format!("parameter {id} is not the model's")))
    })
}

/// The state keyed by places renamed to `ids` (the model's parameter ids in visit order).
pub(crate) fn by_id(bytes: Vec<u8>, ids: &[u64]) -> Result<Vec<u8>, ModelError> {
    renamed(bytes, |place| {
        usize::try_from(place)
            .ok()
            .and_then(|k| ids.get(k).copied())
            .ok_or_else(|| error(format!("an entry for parameter {place}, but the model has {} parameters", ids.len())))
    })
}
