//! `Model`, `Data` and the rigid-body algorithms, Pinocchio-style.

use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use telehand_kinematics as k;

use crate::arrays::{matrix_to_py, se3_to_py, vec_to_py, vector_into};
use crate::errors;

/// A robot model loaded from URDF: joints in the URDF's file order, named
/// frames for every link and fixed joint, gravity (0, 0, -9.81).
#[pyclass(module = "telehand._telehand", frozen)]
pub struct Model {
    pub inner: k::Model,
}

#[pymethods]
impl Model {
    /// Loads a URDF file. Raises ModelError naming the file and what is wrong.
    #[staticmethod]
    fn from_urdf(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let m = py.detach(|| k::Model::from_urdf_file(&path)).map_err(errors::kin)?;
        Ok(Self { inner: m })
    }

    /// Parses URDF text.
    #[staticmethod]
    fn from_urdf_string(text: &str) -> PyResult<Self> {
        Ok(Self { inner: k::Model::from_urdf_str(text).map_err(errors::kin)? })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// Number of configuration variables.
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq
    }
    /// Number of velocity variables.
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv
    }
    /// Number of frames.
    #[getter]
    fn nframes(&self) -> usize {
        self.inner.frames.len()
    }
    /// Movable joint names, in `q` order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().map(str::to_string).collect()
    }
    /// Frame names, in frame-id order.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frames.iter().map(|f| f.name.clone()).collect()
    }
    /// Gravity (m/s²), shape (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.inner.gravity.as_slice())
    }
    /// Lower position limits, shape (nq,).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.inner.lower_limits())
    }
    /// Upper position limits, shape (nq,).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.inner.upper_limits())
    }
    /// Effort (torque) limits, shape (nv,).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &per_dof(&self.inner, |j| j.limits.effort))
    }
    /// Velocity limits, shape (nv,).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &per_dof(&self.inner, |j| j.limits.velocity))
    }
    /// Total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }
    /// The file the model came from, or `<string>`.
    #[getter]
    fn origin(&self) -> String {
        self.inner.origin.clone()
    }
    /// The mid-range configuration, shape (nq,).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.inner.neutral_mid_range())
    }
    /// The id of a frame. Raises ArgumentError for an unknown name.
    fn frame_id(&self, name: &str) -> PyResult<usize> {
        self.inner.frame_id(name).map_err(errors::kin)
    }
    /// The index in `q` of a joint. Raises ArgumentError for an unknown name.
    fn joint_index(&self, name: &str) -> PyResult<usize> {
        let id = self.inner.joint_id(name).map_err(errors::kin)?;
        Ok(self.inner.joints[id].idx_v)
    }
    /// The indices in `q` of the joints that move a frame (root to tip).
    fn chain_indices(&self, frame: usize) -> PyResult<Vec<usize>> {
        check_frame(&self.inner, frame)?;
        Ok(self.inner.chain_indices(frame))
    }
    fn __repr__(&self) -> String {
        format!("Model(name={:?}, nq={}, nframes={})", self.inner.name, self.inner.nq, self.inner.frames.len())
    }
}

/// One value per velocity variable, from each movable joint.
pub fn per_dof(model: &k::Model, f: impl Fn(&k::Joint) -> f64) -> Vec<f64> {
    let mut v = vec![0.0; model.nv];
    for j in &model.joints {
        if !matches!(j.kind, k::JointKind::Universe) {
            v[j.idx_v] = f(j);
        }
    }
    v
}

fn check_frame(model: &k::Model, frame: usize) -> PyResult<()> {
    if frame < model.frames.len() {
        Ok(())
    } else {
        Err(crate::errors::argument_error(format!(
            "frame id {frame} out of range (model has {} frames)",
            model.frames.len()
        )))
    }
}

/// The preallocated workspace of the algorithms for one model.
#[pyclass(module = "telehand._telehand")]
pub struct Data {
    pub inner: k::Data,
    nv: usize,
    njoints: usize,
    nframes: usize,
    fk_done: bool,
    jac: DMatrix<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

impl Data {
    fn check(&self, model: &k::Model) -> PyResult<()> {
        if model.nv != self.nv || model.njoints() != self.njoints || model.frames.len() != self.nframes {
            return Err(crate::errors::argument_error("data was made for another model"));
        }
        Ok(())
    }
}

#[pymethods]
impl Data {
    /// A workspace for `model`.
    #[new]
    fn new(model: &Model) -> Self {
        let m = &model.inner;
        Self {
            inner: k::Data::new(m),
            nv: m.nv,
            njoints: m.njoints(),
            nframes: m.frames.len(),
            fk_done: false,
            jac: DMatrix::zeros(6, m.nv),
            q: vec![0.0; m.nv],
            v: vec![0.0; m.nv],
            a: vec![0.0; m.nv],
        }
    }

    /// The placement (4x4, world from frame) of one frame after
    /// `frames_forward_kinematics`.
    fn frame_placement<'py>(&self, py: Python<'py>, frame: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if frame >= self.nframes {
            return Err(crate::errors::argument_error(format!(
                "frame id {frame} out of range ({} frames)",
                self.nframes
            )));
        }
        Ok(se3_to_py(py, &self.inner.omf[frame]))
    }

    /// Every frame placement, shape (nframes, 4, 4).
    fn frame_placements<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let mut v = Vec::with_capacity(self.nframes * 16);
        for p in &self.inner.omf {
            let h = p.to_homogeneous();
            for i in 0..4 {
                for j in 0..4 {
                    v.push(h[(i, j)]);
                }
            }
        }
        PyArray1::from_vec(py, v).reshape([self.nframes, 4, 4]).expect("shape")
    }

    /// The joint placements (4x4, world from joint), shape (njoints, 4, 4); joint 0 is the universe.
    fn joint_placements<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let mut v = Vec::with_capacity(self.njoints * 16);
        for p in &self.inner.omi {
            let h = p.to_homogeneous();
            for i in 0..4 {
                for j in 0..4 {
                    v.push(h[(i, j)]);
                }
            }
        }
        PyArray1::from_vec(py, v).reshape([self.njoints, 4, 4]).expect("shape")
    }

    fn __repr__(&self) -> String {
        format!("Data(nv={}, nframes={})", self.nv, self.nframes)
    }
}

/// Forward kinematics of every joint and frame for `q` (shape (nq,)).
#[pyfunction]
pub fn frames_forward_kinematics(model: &Model, mut data: PyRefMut<'_, Data>, q: &Bound<'_, PyAny>) -> PyResult<()> {
    data.check(&model.inner)?;
    let d = &mut *data;
    vector_into(q, "q", &mut d.q)?;
    k::frames_forward_kinematics(&model.inner, &mut d.inner, &d.q).map_err(errors::kin)?;
    d.fk_done = true;
    Ok(())
}

fn reference(name: &str) -> PyResult<k::ReferenceFrame> {
    Ok(match name {
        "world" | "WORLD" => k::ReferenceFrame::World,
        "local_world_aligned" | "LOCAL_WORLD_ALIGNED" => k::ReferenceFrame::LocalWorldAligned,
        "local" | "LOCAL" => k::ReferenceFrame::Local,
        other => {
            return Err(crate::errors::argument_error(format!(
                "reference frame {other:?}: expected 'world', 'local_world_aligned' or 'local'"
            )));
        }
    })
}

/// The 6 x nv geometric Jacobian `[v; ω]` of a frame at the configuration
/// of the last `frames_forward_kinematics` call. `reference` is 'world',
/// 'local_world_aligned' or 'local' (Pinocchio's ReferenceFrame).
#[pyfunction]
#[pyo3(signature = (model, data, frame, reference = "local_world_aligned"))]
pub fn frame_jacobian<'py>(
    py: Python<'py>,
    model: &Model,
    mut data: PyRefMut<'_, Data>,
    frame: usize,
    reference: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    data.check(&model.inner)?;
    check_frame(&model.inner, frame)?;
    let r = self::reference(reference)?;
    if !data.fk_done {
        return Err(crate::errors::argument_error("call frames_forward_kinematics before frame_jacobian"));
    }
    let d = &mut *data;
    k::frame_jacobian(&model.inner, &d.inner, frame, r, d.jac.as_view_mut()).map_err(errors::kin)?;
    Ok(matrix_to_py(py, &d.jac))
}

/// Inverse dynamics τ = M(q) a + C(q, v) v + g(q), shape (nv,).
#[pyfunction]
pub fn rnea<'py>(
    py: Python<'py>,
    model: &Model,
    mut data: PyRefMut<'_, Data>,
    q: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
    a: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    data.check(&model.inner)?;
    let d = &mut *data;
    vector_into(q, "q", &mut d.q)?;
    vector_into(v, "v", &mut d.v)?;
    vector_into(a, "a", &mut d.a)?;
    let tau = k::rnea(&model.inner, &mut d.inner, &d.q, &d.v, &d.a).map_err(errors::kin)?;
    Ok(vec_to_py(py, tau.as_slice()))
}

/// The joint-space mass matrix M(q), shape (nv, nv), symmetric.
#[pyfunction]
pub fn crba<'py>(
    py: Python<'py>,
    model: &Model,
    mut data: PyRefMut<'_, Data>,
    q: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    data.check(&model.inner)?;
    let d = &mut *data;
    vector_into(q, "q", &mut d.q)?;
    let m = k::crba(&model.inner, &mut d.inner, &d.q).map_err(errors::kin)?;
    Ok(matrix_to_py(py, m))
}

/// The generalised gravity g(q), shape (nv,).
#[pyfunction]
pub fn compute_generalized_gravity<'py>(
    py: Python<'py>,
    model: &Model,
    mut data: PyRefMut<'_, Data>,
    q: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    data.check(&model.inner)?;
    let d = &mut *data;
    vector_into(q, "q", &mut d.q)?;
    let g = k::compute_generalized_gravity(&model.inner, &mut d.inner, &d.q).map_err(errors::kin)?;
    Ok(vec_to_py(py, g.as_slice()))
}

/// The non-linear effects C(q, v) v + g(q), shape (nv,).
#[pyfunction]
pub fn nonlinear_effects<'py>(
    py: Python<'py>,
    model: &Model,
    mut data: PyRefMut<'_, Data>,
    q: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    data.check(&model.inner)?;
    let d = &mut *data;
    vector_into(q, "q", &mut d.q)?;
    vector_into(v, "v", &mut d.v)?;
    let n = k::nonlinear_effects(&model.inner, &mut d.inner, &d.q, &d.v).map_err(errors::kin)?;
    Ok(vec_to_py(py, n.as_slice()))
}

/// Forward dynamics q̈ = M⁻¹ (τ − C v − g), shape (nv,).
#[pyfunction]
pub fn forward_dynamics<'py>(
    py: Python<'py>,
    model: &Model,
    mut data: PyRefMut<'_, Data>,
    q: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
    tau: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    data.check(&model.inner)?;
    let d = &mut *data;
    vector_into(q, "q", &mut d.q)?;
    vector_into(v, "v", &mut d.v)?;
    vector_into(tau, "tau", &mut d.a)?;
    let dd = k::forward_dynamics(&model.inner, &mut d.inner, &d.q, &d.v, &d.a).map_err(errors::kin)?;
    Ok(vec_to_py(py, dd.as_slice()))
}

/// Forward kinematics of one frame over a batch of configurations, shape
/// (n, nq) in, (n, 4, 4) out; the GIL is released while it runs.
#[pyfunction]
pub fn frame_placements_batch<'py>(
    py: Python<'py>,
    model: &Model,
    frame: usize,
    q: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    use crate::arrays::{Dim, f64_array};
    check_frame(&model.inner, frame)?;
    let nq = model.inner.nq;
    let (qs, shape) = f64_array(q, "q", &[Dim::Any, Dim::N(nq)])?;
    let n = shape[0];
    let m = &model.inner;
    let out = py.detach(|| -> Result<Vec<f64>, k::KinematicsError> {
        let mut data = k::Data::new(m);
        let mut out = Vec::with_capacity(n * 16);
        for row in qs.chunks(nq) {
            k::frames_forward_kinematics(m, &mut data, row)?;
            let h = data.omf[frame].to_homogeneous();
            for i in 0..4 {
                for j in 0..4 {
                    out.push(h[(i, j)]);
                }
            }
        }
        Ok(out)
    });
    let out = out.map_err(errors::kin)?;
    PyArray1::from_vec(py, out).reshape([n, 4, 4])
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Data>()?;
    m.add_function(wrap_pyfunction!(frames_forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(rnea, m)?)?;
    m.add_function(wrap_pyfunction!(crba, m)?)?;
    m.add_function(wrap_pyfunction!(compute_generalized_gravity, m)?)?;
    m.add_function(wrap_pyfunction!(nonlinear_effects, m)?)?;
    m.add_function(wrap_pyfunction!(forward_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(frame_placements_batch, m)?)?;
    Ok(())
}
