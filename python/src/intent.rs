//! The intent estimator (the paper's Algorithm 2).

use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use telehand_intent::{EstimatorConfig, Integration};
use telehand_msgs::{GLOVE_ENCODERS, GloveSample as Msg, Header};

use crate::arrays::{Dim, f64_array, matrix_to_py, vec_to_py};
use crate::errors;
use crate::glove::GloveSample;

/// One estimate: the goal rotation θ (rotation vector, rad, hand frame) and
/// its rates, for the sample `seq` stamped `stamp_ns`.
#[pyclass(module = "telehand._telehand", frozen)]
#[derive(Clone)]
pub struct Estimate {
    inner: telehand_intent::Estimate,
}

#[pymethods]
impl Estimate {
    /// The sample's sequence number.
    #[getter]
    fn seq(&self) -> u64 {
        self.inner.seq
    }
    /// The sample's stamp (ns).
    #[getter]
    fn stamp_ns(&self) -> u64 {
        self.inner.stamp_ns
    }
    /// The step (s) integrated.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }
    /// The goal rotation vector θ (rad), shape (3,).
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.inner.theta.as_slice())
    }
    /// The goal rotation matrix R(θ), shape (3, 3).
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_to_py(py, &nalgebra::DMatrix::from_column_slice(3, 3, self.inner.rotation.as_slice()))
    }
    /// The object displacement d (m), shape (3,) (zero in rotation-only mode).
    #[getter]
    fn displacement<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.inner.displacement.as_slice())
    }
    /// The object's angular velocity ω (rad/s), shape (3,).
    #[getter]
    fn omega<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.inner.omega.as_slice())
    }
    /// The object's linear velocity v (m/s), shape (3,).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.inner.velocity.as_slice())
    }
    /// How far (s) the jitter filter's output has trailed the encoders
    /// while they moved, over the last second; 0 without the filter.
    #[getter]
    fn filter_lag_s(&self) -> f64 {
        self.inner.filter_lag_s
    }
    fn __repr__(&self) -> String {
        let t = self.inner.theta;
        format!("Estimate(seq={}, theta=[{:.4}, {:.4}, {:.4}])", self.inner.seq, t.x, t.y, t.z)
    }
}

/// The Dexmo-to-Allegro intent estimator: `$'_o = pinv(J_o) J_HG q̇'`,
/// integrated to the goal rotation θ.
#[pyclass(module = "telehand._telehand")]
pub struct IntentEstimator {
    inner: telehand_intent::IntentEstimator,
}

#[pymethods]
impl IntentEstimator {
    /// `integration`: 'paper' (θ += ω dt) or 'so3' (R <- R exp([ω] dt));
    /// `rotation_only` sets v = 0; `hand_reference`: the Allegro
    /// configuration (16,) at which the glove is bound (default the
    /// crate's ALLEGRO_REFERENCE); `contacts`: 'paper' (the hand's
    /// reference grasp) or 'glove' (the operator's grasp as the glove
    /// measures it, as the daemon's master.estimator); `calibration`: an
    /// operator calibration file (`teleopd calibrate`) made for this glove
    /// and `contacts`, applied to every angular velocity;
    /// `jitter_cutoff_hz`, `jitter_speed_gain`, `jitter_speed_cutoff_hz`,
    /// `jitter_speed_floor_rise`, `jitter_speed_floor_margin`, `jitter_settle_s`: the encoders' jitter filter as the
    /// daemon's `master.jitter_*` keys (off at a cutoff of 0, the default).
    #[new]
    #[pyo3(signature = (integration = "paper", rotation_only = true, rcond = 1e-6, max_gap_s = 0.25, hand_reference = None, contacts = "paper", calibration = None, jitter_cutoff_hz = 0.0, jitter_speed_gain = 0.0, jitter_speed_cutoff_hz = 1.0, jitter_speed_floor_rise = 0.0, jitter_speed_floor_margin = 0.0, jitter_settle_s = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        integration: &str,
        rotation_only: bool,
        rcond: f64,
        max_gap_s: f64,
        hand_reference: Option<&Bound<'_, PyAny>>,
        contacts: &str,
        calibration: Option<std::path::PathBuf>,
        jitter_cutoff_hz: f64,
        jitter_speed_gain: f64,
        jitter_speed_cutoff_hz: f64,
        jitter_speed_floor_rise: f64,
        jitter_speed_floor_margin: f64,
        jitter_settle_s: f64,
    ) -> PyResult<Self> {
        if !(jitter_cutoff_hz >= 0.0
            && jitter_speed_gain >= 0.0
            && jitter_speed_cutoff_hz > 0.0
            && jitter_speed_floor_rise >= 0.0
            && jitter_speed_floor_margin >= 0.0
            && jitter_settle_s >= 0.0)
        {
            return Err(crate::errors::argument_error(format!(
                "jitter: cutoff {jitter_cutoff_hz} Hz, speed gain {jitter_speed_gain}, speed floor rise \
                 {jitter_speed_floor_rise}, margin {jitter_speed_floor_margin} and settling {jitter_settle_s} s must \
                 be >= 0, speed cutoff {jitter_speed_cutoff_hz} Hz > 0"
            )));
        }
        let contacts = match contacts {
            "paper" => telehand_intent::ContactModel::Paper,
            "glove" => telehand_intent::ContactModel::Glove,
            other => {
                return Err(crate::errors::argument_error(format!("contacts {other:?}: expected 'paper' or 'glove'")));
            }
        };
        let integration = match integration {
            "paper" => Integration::Paper,
            "so3" => Integration::So3,
            other => {
                return Err(crate::errors::argument_error(format!("integration {other:?}: expected 'paper' or 'so3'")));
            }
        };
        let jitter = telehand_intent::JitterConfig {
            min_cutoff_hz: jitter_cutoff_hz,
            speed_gain: jitter_speed_gain,
            speed_cutoff_hz: jitter_speed_cutoff_hz,
            speed_floor_rise: jitter_speed_floor_rise,
            speed_floor_margin: jitter_speed_floor_margin,
            settle_s: jitter_settle_s,
        };
        let mut cfg = EstimatorConfig {
            integration,
            rotation_only,
            rcond,
            max_gap_s,
            contacts,
            jitter,
            ..EstimatorConfig::default()
        };
        if let Some(r) = hand_reference {
            cfg.hand_reference = crate::arrays::vector(r, "hand_reference", 16)?;
        }
        let mut inner = telehand_intent::IntentEstimator::dexmo_allegro(cfg).map_err(errors::intent)?;
        if let Some(path) = calibration {
            let c = telehand_intent::Calibration::from_file(&path).map_err(errors::intent)?;
            let origin = path.display().to_string();
            c.check_matches(inner.glove_name(), contacts, &origin).map_err(errors::intent)?;
            inner.set_calibration(c.matrix());
        }
        Ok(Self { inner })
    }

    /// Integrates one sample. Raises SampleRejected for a non-finite or
    /// out-of-range encoder or a stamp not after the last accepted one
    /// (the sample is counted and the estimate is unchanged).
    fn step(&mut self, sample: &GloveSample) -> PyResult<Estimate> {
        let e = self.inner.step(&sample.inner).map_err(errors::intent)?;
        Ok(Estimate { inner: *e })
    }

    /// Integrates a batch: `stamp_ns` (n,) uint64 or float64 ns, `encoders`
    /// (n, 11). Returns θ for each sample, shape (n, 3); rows of rejected
    /// samples hold the last accepted θ (see `counts`). GIL released.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        stamp_ns: &Bound<'_, PyAny>,
        encoders: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (enc, shape) = f64_array(encoders, "encoders", &[Dim::Any, Dim::N(GLOVE_ENCODERS)])?;
        let n = shape[0];
        let stamps: Vec<u64> = if let Ok(a) = stamp_ns.cast::<numpy::PyArray1<u64>>() {
            a.to_vec()?
        } else {
            let (s, _) = f64_array(stamp_ns, "stamp_ns", &[Dim::N(n)])?;
            s.iter().map(|&x| x as u64).collect()
        };
        if stamps.len() != n {
            return Err(crate::errors::shape_error(format!(
                "stamp_ns: expected shape ({n},), got ({},)",
                stamps.len()
            )));
        }
        let est = &mut self.inner;
        let out = py.detach(|| {
            let mut out = Vec::with_capacity(n * 3);
            let mut s = Msg::default();
            for i in 0..n {
                s.header = Header { seq: i as u64, stamp_ns: stamps[i] };
                s.encoders.copy_from_slice(&enc[i * GLOVE_ENCODERS..(i + 1) * GLOVE_ENCODERS]);
                let _ = est.step(&s);
                out.extend_from_slice(est.estimate().theta.as_slice());
            }
            out
        });
        PyArray1::from_vec(py, out).reshape([n, 3])
    }

    /// The latest estimate.
    #[getter]
    fn estimate(&self) -> Estimate {
        Estimate { inner: *self.inner.estimate() }
    }

    /// Accepted and rejected sample counts.
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.inner.counts();
        let d = PyDict::new(py);
        d.set_item("accepted", c.accepted)?;
        d.set_item("non_finite", c.non_finite)?;
        d.set_item("out_of_range", c.out_of_range)?;
        d.set_item("time_not_increasing", c.time_not_increasing)?;
        d.set_item("gaps", c.gaps)?;
        Ok(d)
    }

    /// Starts again from θ = 0 (a new grasp); the counts are kept.
    fn reset(&mut self) {
        self.inner.reset()
    }

    /// Takes the current glove posture as the zero of θ.
    fn rezero(&mut self) {
        self.inner.rezero()
    }

    /// The contact points r_i on the object (hand frame, m), shape (k, 3).
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = self.inner.contacts();
        let v: Vec<f64> = c.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        PyArray1::from_vec(py, v).reshape([c.len(), 3])
    }

    /// The object's centre (hand frame, m), shape (3,).
    #[getter]
    fn object_centre<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, self.inner.object_centre().as_slice())
    }
}

/// A rotation vector of the (left) glove's frame in the (right) hand's
/// frame, as the Dexmo-to-Allegro binding mirrors it: the synthetic
/// operator's `truth_rotation` in the frame of the estimator's θ.
#[pyfunction]
pub fn mirror_rotation<'py>(py: Python<'py>, w: &Bound<'_, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let one = matches!(w.getattr("ndim").and_then(|n| n.extract::<usize>()), Ok(1))
        || w.is_instance_of::<pyo3::types::PyList>()
        || w.is_instance_of::<pyo3::types::PyTuple>();
    let (v, n) = if one {
        (f64_array(w, "w", &[Dim::N(3)])?.0, 1)
    } else {
        let (v, shape) = f64_array(w, "w", &[Dim::Any, Dim::N(3)])?;
        (v, shape[0])
    };
    let b = telehand_intent::Binding::dexmo_to_allegro();
    let out: Vec<f64> =
        v.chunks(3).flat_map(|c| <[f64; 3]>::from(b.mirror_rotation(&Vector3::new(c[0], c[1], c[2])))).collect();
    let a = PyArray1::from_vec(py, out);
    if one { Ok(a.into_any()) } else { Ok(a.reshape([n, 3])?.into_any()) }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Estimate>()?;
    m.add_class::<IntentEstimator>()?;
    m.add_function(wrap_pyfunction!(mirror_rotation, m)?)?;
    Ok(())
}
