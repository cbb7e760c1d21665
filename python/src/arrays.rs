//! numpy argument checking: float64 arrays of a stated shape, with errors
//! that name the argument, the expected shape and what was given.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

/// A dimension of an expected shape: fixed, or any length.
#[derive(Clone, Copy)]
pub enum Dim {
    /// Exactly this length.
    N(usize),
    /// Any length.
    Any,
}

fn shape_text(shape: &[Dim]) -> String {
    let parts: Vec<String> = shape
        .iter()
        .map(|d| match d {
            Dim::N(n) => n.to_string(),
            Dim::Any => "n".to_string(),
        })
        .collect();
    format!("({}{})", parts.join(", "), if shape.len() == 1 { "," } else { "" })
}

/// Reads a float64 array argument of the expected shape into a contiguous
/// Vec (row-major), returning the actual shape. Lists and tuples of numbers
/// are accepted and converted; numpy arrays must be float64 (no silent
/// casts of int or float32 arrays: a DTypeError says what to do).
pub fn f64_array(obj: &Bound<'_, PyAny>, name: &str, shape: &[Dim]) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let py = obj.py();
    let owned;
    let arr: &Bound<'_, PyAny> = if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let np = py.import("numpy")?;
        owned = np.call_method1("asarray", (obj, "float64")).map_err(|e| {
            crate::errors::dtype_error(format!("{name}: cannot convert the sequence to a float64 array: {e}"))
        })?;
        &owned
    } else {
        obj
    };
    let Ok(untyped) = arr.cast::<PyUntypedArray>() else {
        return Err(crate::errors::dtype_error(format!(
            "{name}: expected a numpy float64 array of shape {}, got {}",
            shape_text(shape),
            arr.get_type().name()?
        )));
    };
    let Ok(typed) = untyped.cast::<PyArrayDyn<f64>>() else {
        return Err(crate::errors::dtype_error(format!(
            "{name}: expected dtype float64, got {} (use np.asarray(x, dtype=np.float64))",
            untyped.dtype()
        )));
    };
    let got: Vec<usize> = untyped.shape().to_vec();
    let ok = got.len() == shape.len()
        && got.iter().zip(shape).all(|(g, d)| match d {
            Dim::N(n) => g == n,
            Dim::Any => true,
        });
    if !ok {
        let got_text: Vec<Dim> = got.iter().map(|&g| Dim::N(g)).collect();
        return Err(crate::errors::shape_error(format!(
            "{name}: expected shape {}, got {}",
            shape_text(shape),
            shape_text(&got_text)
        )));
    }
    let ro = typed.try_readonly()?;
    let v: Vec<f64> = match ro.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => ro.as_array().iter().copied().collect(),
    };
    Ok((v, got))
}

/// A float64 vector of length `n`.
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    Ok(f64_array(obj, name, &[Dim::N(n)])?.0)
}

/// A float64 vector written into a preallocated buffer (the fast path of
/// per-sample calls: no allocation when `obj` is a contiguous array).
pub fn vector_into(obj: &Bound<'_, PyAny>, name: &str, out: &mut [f64]) -> PyResult<()> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>()
        && let Ok(ro) = a.try_readonly()
        && let Ok(s) = ro.as_slice()
        && ro.ndim() == 1
        && s.len() == out.len()
    {
        out.copy_from_slice(s);
        return Ok(());
    }
    let v = vector(obj, name, out.len())?;
    out.copy_from_slice(&v);
    Ok(())
}

/// A 4x4 homogeneous transform as an `Se3` (the bottom row is not checked
/// beyond shape; the rotation block is used as given).
pub fn se3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<telehand_kinematics::spatial::Se3> {
    let (v, _) = f64_array(obj, name, &[Dim::N(4), Dim::N(4)])?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(crate::errors::argument_error(format!("{name}: not finite")));
    }
    let r = nalgebra::Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
    let t = nalgebra::Vector3::new(v[3], v[7], v[11]);
    Ok(telehand_kinematics::spatial::Se3::new(r, t))
}

/// An `Se3` as a 4x4 numpy array.
pub fn se3_to_py<'py>(py: Python<'py>, p: &telehand_kinematics::spatial::Se3) -> Bound<'py, numpy::PyArray2<f64>> {
    let h = p.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4).map(|i| (0..4).map(|j| h[(i, j)]).collect()).collect();
    numpy::PyArray2::from_vec2(py, &rows).expect("4x4")
}

/// A column-major nalgebra matrix as a row-major numpy array.
pub fn matrix_to_py<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, numpy::PyArray2<f64>> {
    let (r, c) = m.shape();
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(m[(i, j)]);
        }
    }
    numpy::PyArray1::from_vec(py, v).reshape([r, c]).expect("shape")
}

pub fn vec_to_py<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, numpy::PyArray1<f64>> {
    numpy::PyArray1::from_slice(py, v)
}
