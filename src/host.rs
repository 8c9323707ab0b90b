//! Host tensors: a shape and row-major f32 data, the currency between burn tensors, golden
//! files and the evaluation code.

use burn::tensor::{Device, Tensor, TensorData};

use crate::error::{Error, Result};

/// A row-major float32 array with its shape. A scalar has shape `[]` and one element.
#[derive(Debug, Clone, PartialEq)]
pub struct HostTensor {
    /// Dimensions, outermost first.
    pub shape: Vec<usize>,
    /// `shape.iter().product()` values, row-major.
    pub data: Vec<f32>,
}

impl HostTensor {
    /// A tensor of `shape` holding `data`.
    ///
    /// # Panics
    /// If `data.len()` is not the product of `shape`.
    pub fn new(shape: Vec<usize>, data: Vec<f32>) -> Self {
        let count: usize = shape.iter().product();
        assert_eq!(
            count,
            data.len(),
            "HostTensor::new: shape {shape:?} needs {count} values, got {}",
            data.len()
        );
        HostTensor { shape, data }
    }

    /// A scalar (shape `[]`).
    pub fn scalar(value: f32) -> Self {
        HostTensor { shape: Vec::new(), data: vec![value] }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// True when the tensor has no elements.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Reads a burn float tensor back to the host.
    ///
    /// # Panics
    /// If the tensor's elements cannot be converted to f32.
    pub fn from_tensor<const D: usize>(tensor: Tensor<D>) -> Self {
        let shape = tensor.dims().to_vec();
        let data = tensor
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .expect("HostTensor::from_tensor: a float tensor converts to f32");
        HostTensor { shape, data }
    }

    /// Like [`HostTensor::from_tensor`] for a one-element tensor, giving shape `[]`.
    pub fn scalar_from_tensor<const D: usize>(tensor: Tensor<D>) -> Self {
        let mut host = Self::from_tensor(tensor);
        assert_eq!(host.data.len(), 1, "scalar_from_tensor: expected one element");
        host.shape.clear();
        host
    }

    /// Uploads to `device` as a rank-`D` tensor.
    ///
    /// # Errors
    /// If the rank of `self` is not `D` (`what` names the value in the message).
    pub fn to_tensor<const D: usize>(&self, device: &Device, what: &str) -> Result<Tensor<D>> {
        if self.shape.len() != D {
            return Err(Error::invalid(
                what,
                format!("expected a rank-{D} tensor, found shape {:?}", self.shape),
            ));
        }
        let data = TensorData::new(self.data.clone(), self.shape.clone());
        Ok(Tensor::from_data(data, device))
    }
}
