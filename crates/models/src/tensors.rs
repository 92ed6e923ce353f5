//! Moving row-major f32 data in and out of Burn tensors.

use burn::tensor::{Device, Tensor, TensorData};

/// A `[rows, cols]` tensor from row-major data.
pub fn matrix(data: Vec<f32>, rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    assert_eq!(data.len(), rows * cols, "matrix: {} values for {rows}x{cols}", data.len());
    Tensor::from_data(TensorData::new(data, [rows, cols]), device)
}

/// All values of a tensor, row-major.
pub fn to_vec<const D: usize>(tensor: Tensor<D>) -> Vec<f32> {
    tensor.into_data().try_into_vec::<f32>().expect("tensors here are f32")
}

/// A `[rows, cols]` tensor as rows.
pub fn to_rows(tensor: Tensor<2>) -> Vec<Vec<f32>> {
    let cols = tensor.dims()[1];
    to_vec(tensor).chunks(cols.max(1)).map(<[f32]>::to_vec).collect()
}

/// The rows `rows` of a row-major `[_, width]` slice, row-major: how batches are drawn.
pub fn gather_rows(data: &[f32], width: usize, rows: &[usize]) -> Vec<f32> {
    let mut out = Vec::with_capacity(rows.len() * width);
    for &r in rows {
        out.extend_from_slice(&data[r * width..(r + 1) * width]);
    }
    out
}
