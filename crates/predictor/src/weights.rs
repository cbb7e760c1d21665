//! Reading and validating the tensors of a model file (private).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use safetensors::{Dtype, SafeTensors};

use crate::{PredictorError, Result};

/// The tensors of one file; every `take` is checked for name, dtype, shape
/// and finiteness, and `finish` refuses tensors nobody asked for.
pub(crate) struct Weights<'a> {
    path: PathBuf,
    st: SafeTensors<'a>,
    taken: BTreeSet<String>,
}

impl<'a> Weights<'a> {
    pub(crate) fn new(path: &Path, bytes: &'a [u8]) -> Result<Self> {
        let st = SafeTensors::deserialize(bytes)
            .map_err(|e| PredictorError::Format { path: path.to_path_buf(), reason: e.to_string() })?;
        Ok(Self { path: path.to_path_buf(), st, taken: BTreeSet::new() })
    }

    /// The tensor `name` as f32 values, which must have `shape`.
    pub(crate) fn take(&mut self, name: &str, shape: &[usize]) -> Result<Vec<f32>> {
        let path = || self.path.clone();
        let view = self
            .st
            .tensor(name)
            .map_err(|_| PredictorError::MissingTensor { path: path(), tensor: name.to_string() })?;
        if view.dtype() != Dtype::F32 {
            return Err(PredictorError::Dtype {
                path: path(),
                tensor: name.to_string(),
                found: format!("{:?}", view.dtype()),
            });
        }
        if view.shape() != shape {
            return Err(PredictorError::Shape {
                path: path(),
                tensor: name.to_string(),
                found: view.shape().to_vec(),
                expected: shape.to_vec(),
            });
        }
        let v: Vec<f32> = view.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        if v.iter().any(|x| !x.is_finite()) {
            return Err(PredictorError::NonFiniteWeight { path: path(), tensor: name.to_string() });
        }
        self.taken.insert(name.to_string());
        Ok(v)
    }

    /// Fails if the file holds a tensor that was not taken.
    pub(crate) fn finish(self) -> Result<()> {
        let mut names = self.st.names();
        names.sort();
        match names.into_iter().find(|n| !self.taken.contains(*n)) {
            Some(n) => Err(PredictorError::UnexpectedTensor { path: self.path, tensor: n.to_string() }),
            None => Ok(()),
        }
    }
}
