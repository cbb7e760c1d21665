//! The synthetic glove operator, glove samples and the dataset export.

use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use telehand_glove::{Axis, DatasetSpec, GloveSource, MotionModel, ObjectSpec, OperatorProfile, Shape, TaskSpec};
use telehand_intent::{Calibration, ContactModel, EstimatorConfig, Integration, IntentEstimator};
use telehand_msgs::{GLOVE_ENCODERS, GloveSample as Msg, Header};

use crate::arrays::{vec_to_py, vector};
use crate::errors;

pub fn axis_of(name: &str) -> PyResult<Axis> {
    Ok(match name {
        "x" | "X" => Axis::X,
        "y" | "Y" => Axis::Y,
        "z" | "Z" => Axis::Z,
        other => return Err(crate::errors::argument_error(format!("axis {other:?}: expected 'x', 'y' or 'z'"))),
    })
}

pub fn shape_of(name: &str) -> PyResult<Shape> {
    Ok(match name {
        "cube" => Shape::Cube,
        "cylinder" => Shape::Cylinder,
        "sphere" => Shape::Sphere,
        other => {
            return Err(crate::errors::argument_error(format!(
                "shape {other:?}: expected 'cube', 'cylinder' or 'sphere'"
            )));
        }
    })
}

/// One glove reading: 11 encoder angles (rad), a header (seq, stamp_ns)
/// and, from the synthetic operator, the true object rotation (glove frame).
#[pyclass(module = "telehand._telehand")]
#[derive(Clone)]
pub struct GloveSample {
    pub inner: Msg,
}

#[pymethods]
impl GloveSample {
    /// A sample from its fields; `encoders` has shape (11,).
    #[new]
    #[pyo3(signature = (seq, stamp_ns, encoders, truth_rotation = None, task = 0))]
    fn new(
        seq: u64,
        stamp_ns: u64,
        encoders: &Bound<'_, PyAny>,
        truth_rotation: Option<&Bound<'_, PyAny>>,
        task: u32,
    ) -> PyResult<Self> {
        let mut m = Msg { header: Header { seq, stamp_ns }, task, ..Msg::default() };
        m.encoders.copy_from_slice(&vector(encoders, "encoders", GLOVE_ENCODERS)?);
        if let Some(t) = truth_rotation {
            m.truth_rotation.copy_from_slice(&vector(t, "truth_rotation", 3)?);
            m.has_truth = 1;
        }
        Ok(Self { inner: m })
    }
    /// Sequence number.
    #[getter]
    fn seq(&self) -> u64 {
        self.inner.header.seq
    }
    /// Timestamp (ns, monotonic).
    #[getter]
    fn stamp_ns(&self) -> u64 {
        self.inner.header.stamp_ns
    }
    /// Encoder angles (rad), shape (11,).
    #[getter]
    fn encoders<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.inner.encoders)
    }
    /// True object rotation vector (rad, glove frame), shape (3,).
    #[getter]
    fn truth_rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.inner.truth_rotation)
    }
    /// Whether `truth_rotation` is known.
    #[getter]
    fn has_truth(&self) -> bool {
        self.inner.has_truth != 0
    }
    /// Task id.
    #[getter]
    fn task(&self) -> u32 {
        self.inner.task
    }
    fn __repr__(&self) -> String {
        format!("GloveSample(seq={}, stamp_ns={})", self.inner.header.seq, self.inner.header.stamp_ns)
    }
}

/// The synthetic operator: move-and-wait rotations of a held object about
/// one axis with the paper's human profile, glove encoders from an IK fit
/// of the glove model to the object's surface, noise and quantisation.
#[pyclass(module = "telehand._telehand")]
pub struct Operator {
    inner: telehand_glove::Operator,
}

#[pymethods]
impl Operator {
    /// `profile`: one of `operator_profiles()`; `shape`: 'cube',
    /// 'cylinder' or 'sphere'; `size` (m); `axis`: 'x', 'y' or 'z';
    /// `duration` (s); `rate` (Hz); `start_ns`: the first sample's stamp.
    #[new]
    #[pyo3(signature = (profile = "steady", shape = "cube", size = 0.055, axis = "x", duration = 10.0, rate = 100.0, seed = 0, start_ns = 0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        profile: &str,
        shape: &str,
        size: f64,
        axis: &str,
        duration: f64,
        rate: f64,
        seed: u64,
        start_ns: u64,
    ) -> PyResult<Self> {
        let p = OperatorProfile::by_name(profile).ok_or_else(|| {
            let names: Vec<String> = OperatorProfile::named().into_iter().map(|p| p.name).collect();
            crate::errors::argument_error(format!("operator profile {profile:?}: expected one of {names:?}"))
        })?;
        let object = ObjectSpec::new(shape_of(shape)?, size);
        let mut task = TaskSpec::new(axis_of(axis)?).with_duration(duration).with_rate(rate);
        task.start_ns = start_ns;
        let op = py.detach(|| telehand_glove::Operator::new(p, object, task, seed)).map_err(errors::glove)?;
        Ok(Self { inner: op })
    }

    /// The next sample, or None when the task is over.
    fn next_sample(&mut self, py: Python<'_>) -> PyResult<Option<GloveSample>> {
        let s = py.detach(|| self.inner.next_sample()).map_err(errors::glove)?;
        Ok(s.map(|inner| GloveSample { inner }))
    }

    /// Every remaining sample as arrays: a dict with `seq` (n,) uint64,
    /// `stamp_ns` (n,) uint64, `encoders` (n, 11), `truth_rotation` (n, 3).
    /// Runs with the GIL released.
    fn samples<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let v = py
            .detach(|| -> telehand_glove::Result<Vec<Msg>> {
                let mut v = Vec::new();
                while let Some(s) = self.inner.next_sample()? {
                    v.push(s);
                }
                Ok(v)
            })
            .map_err(errors::glove)?;
        samples_dict(py, &v)
    }

    /// The planned (noise-free) object angle at time `t` (s from the start).
    fn planned_angle(&mut self, t: f64) -> f64 {
        self.inner.planned_angle(t)
    }

    /// Whether every sample has been produced.
    #[getter]
    fn is_exhausted(&self) -> bool {
        self.inner.is_exhausted()
    }

    /// The number of samples of the task.
    #[getter]
    fn n_samples(&self) -> usize {
        self.inner.task().samples()
    }

    /// The profile's name.
    #[getter]
    fn profile(&self) -> String {
        self.inner.profile().name.clone()
    }
}

pub fn samples_dict<'py>(py: Python<'py>, v: &[Msg]) -> PyResult<Bound<'py, PyDict>> {
    let n = v.len();
    let d = PyDict::new(py);
    d.set_item("seq", PyArray1::from_vec(py, v.iter().map(|s| s.header.seq).collect()))?;
    d.set_item("stamp_ns", PyArray1::from_vec(py, v.iter().map(|s| s.header.stamp_ns).collect()))?;
    let enc: Vec<f64> = v.iter().flat_map(|s| s.encoders).collect();
    d.set_item("encoders", PyArray1::from_vec(py, enc).reshape([n, GLOVE_ENCODERS])?)?;
    let tr: Vec<f64> = v.iter().flat_map(|s| s.truth_rotation).collect();
    d.set_item("truth_rotation", PyArray1::from_vec(py, tr).reshape([n, 3])?)?;
    Ok(d)
}

/// The names of the operator profiles.
#[pyfunction]
pub fn operator_profiles() -> Vec<String> {
    OperatorProfile::named().into_iter().map(|p| p.name).collect()
}

/// The glove's encoder names, in sample order.
#[pyfunction]
pub fn encoder_names() -> Vec<&'static str> {
    telehand_glove::ENCODER_NAMES.to_vec()
}

/// Generates the train/val/test dataset (crates/glove/DATASET.md) and
/// writes it as safetensors to `path`, with the intent estimator's θ
/// (`theta_est` as the daemon computes it with `estimator` and
/// `calibration`, `theta_est_so3`, `theta_est_paper`) and the hand-frame
/// truth (`theta_true_hand`) beside the glove data, exactly as
/// `cargo run -p telehand-intent --example export_dataset` does. `motion`
/// is the model of human motion (`move-and-wait`, `sines`, `via-points`);
/// `calibration` a file (looked up in the working directory, then the
/// source tree) or `""` for none. Returns the number of sequences per split.
/// The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (path, operators = 12, seconds = 16.0, repeats = 1, seed = 2024, rate = 100.0,
                    motion = "move-and-wait", estimator = "glove",
                    calibration = "calibration/synthetic-steady.toml"))]
#[allow(clippy::too_many_arguments)]
pub fn export_dataset<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    operators: usize,
    seconds: f64,
    repeats: usize,
    seed: u64,
    rate: f64,
    motion: &str,
    estimator: &str,
    calibration: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let bad = |what: String| pyo3::exceptions::PyValueError::new_err(what);
    let motion = MotionModel::by_name(motion).ok_or_else(|| bad(format!("unknown motion {motion:?}")))?;
    let contacts = match estimator {
        "glove" => ContactModel::Glove,
        "paper" => ContactModel::Paper,
        other => return Err(bad(format!("unknown estimator {other:?}"))),
    };
    let matrix = if calibration.is_empty() {
        Matrix3::identity()
    } else {
        let mut file = std::path::PathBuf::from(calibration);
        if !file.exists() && file.is_relative() {
            file = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(calibration);
        }
        let c = Calibration::from_file(&file).map_err(errors::intent)?;
        let glove =
            telehand_kinematics::Model::from_urdf_str(telehand_intent::GLOVE_URDF).map_err(|e| bad(e.to_string()))?;
        c.check_matches(&glove.name, contacts, &file.display().to_string()).map_err(errors::intent)?;
        c.matrix()
    };
    let spec =
        DatasetSpec { operators, duration_s: seconds, repeats, seed, rate_hz: rate, motion, ..DatasetSpec::default() };
    let counts = py.detach(|| -> PyResult<[usize; 3]> {
        let seqs = spec.generate(|_| true).map_err(errors::glove)?;
        let mut extras = Vec::new();
        let runs = [
            ("theta_est", contacts, Integration::Paper, matrix),
            ("theta_est_so3", contacts, Integration::So3, matrix),
            ("theta_est_paper", ContactModel::Paper, Integration::Paper, Matrix3::identity()),
        ];
        for (name, contacts, integration, m) in runs {
            let mut v: Vec<Vec<[f64; 3]>> = Vec::with_capacity(seqs.len());
            for q in &seqs {
                let mut est =
                    IntentEstimator::dexmo_allegro(EstimatorConfig { integration, contacts, ..Default::default() })
                        .map_err(errors::intent)?;
                est.set_calibration(m);
                let mut th = Vec::with_capacity(q.samples.len());
                for s in &q.samples {
                    th.push(<[f64; 3]>::from(est.step(s).map_err(errors::intent)?.theta));
                }
                v.push(th);
            }
            extras.push((name, v));
        }
        let binding = telehand_intent::Binding::dexmo_to_allegro();
        let hand_truth: Vec<Vec<[f64; 3]>> = seqs
            .iter()
            .map(|q| {
                q.samples.iter().map(|s| binding.mirror_rotation(&Vector3::from(s.truth_rotation)).into()).collect()
            })
            .collect();
        extras.push(("theta_true_hand", hand_truth));
        spec.write_safetensors(&path, &seqs, &extras).map_err(errors::glove)?;
        let n = |s: telehand_glove::Split| seqs.iter().filter(|q| q.split == s).count();
        Ok([n(telehand_glove::Split::Train), n(telehand_glove::Split::Val), n(telehand_glove::Split::Test)])
    })?;
    let d = PyDict::new(py);
    d.set_item("train", counts[0])?;
    d.set_item("val", counts[1])?;
    d.set_item("test", counts[2])?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<GloveSample>()?;
    m.add_class::<Operator>()?;
    m.add_function(wrap_pyfunction!(operator_profiles, m)?)?;
    m.add_function(wrap_pyfunction!(encoder_names, m)?)?;
    m.add_function(wrap_pyfunction!(export_dataset, m)?)?;
    Ok(())
}
