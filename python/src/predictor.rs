//! Intent predictors: trained models (safetensors) and baselines.

use std::sync::Mutex;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use telehand_predictor::{
    AxisPredictors, ConstantVelocity, Hold, IntentPredictor as _, Kalman, KalmanConfig, Predictor as _,
};

use crate::arrays::{Dim, f64_array};
use crate::errors;

type Boxed = Box<dyn telehand_predictor::Predictor + Send>;

/// One axis's predictor: push θ samples, predict θ̂ m samples ahead.
/// Build with `Predictor.load(path)` (attention-CNN or LSTM safetensors),
/// `constant_velocity`, `kalman` or `hold`.
#[pyclass(module = "telehand._telehand")]
pub struct Predictor {
    inner: Mutex<Boxed>,
    name: &'static str,
    max_lookahead: usize,
    min_samples: usize,
}

impl Predictor {
    fn wrap(p: Boxed) -> Self {
        Self { name: p.name(), max_lookahead: p.max_lookahead(), min_samples: p.min_samples(), inner: Mutex::new(p) }
    }
    fn get(&mut self) -> &mut Boxed {
        self.inner.get_mut().unwrap_or_else(|e| e.into_inner())
    }
    fn check_m(&self, m: usize) -> PyResult<()> {
        if m == 0 || m > self.max_lookahead {
            return Err(crate::errors::argument_error(format!(
                "lookahead m = {m}: expected 1..={} for {}",
                self.max_lookahead, self.name
            )));
        }
        Ok(())
    }
}

#[pymethods]
impl Predictor {
    /// Loads a trained one-channel (per-axis) model. Raises PredictorError
    /// naming the file (also for a three-channel model such as the shipped
    /// models/attention_cnn.safetensors: load those with IntentPredictor.load).
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let p = py.detach(|| telehand_predictor::load_predictor(&path)).map_err(errors::predictor)?;
        Ok(Self::wrap(p))
    }
    /// Constant velocity from the last `k` samples.
    #[staticmethod]
    #[pyo3(signature = (k = 2, max_lookahead = 20))]
    fn constant_velocity(k: usize, max_lookahead: usize) -> PyResult<Self> {
        Ok(Self::wrap(Box::new(ConstantVelocity::new(k, max_lookahead).map_err(errors::predictor)?)))
    }
    /// Kalman filter with a constant-acceleration model.
    #[staticmethod]
    #[pyo3(signature = (max_lookahead = 20, process_noise = 1e-7, measurement_noise = 1e-6, initial_rate_variance = 1e-2))]
    fn kalman(
        max_lookahead: usize,
        process_noise: f64,
        measurement_noise: f64,
        initial_rate_variance: f64,
    ) -> PyResult<Self> {
        let cfg = KalmanConfig { process_noise, measurement_noise, initial_rate_variance, max_lookahead };
        Ok(Self::wrap(Box::new(Kalman::new(cfg).map_err(errors::predictor)?)))
    }
    /// Holds the last sample.
    #[staticmethod]
    #[pyo3(signature = (max_lookahead = 20))]
    fn hold(max_lookahead: usize) -> Self {
        Self::wrap(Box::new(Hold::new(max_lookahead)))
    }

    /// The predictor's name ('attention_cnn', 'lstm', 'constant_velocity', ...).
    #[getter]
    fn name(&self) -> &'static str {
        self.name
    }
    /// The largest m `predict` accepts.
    #[getter]
    fn max_lookahead(&self) -> usize {
        self.max_lookahead
    }
    /// Samples needed before `predict` returns a value.
    #[getter]
    fn min_samples(&self) -> usize {
        self.min_samples
    }

    /// Appends a sample θ (rad) stamped `t_ns`. Raises PredictorError for a
    /// non-finite θ.
    fn push(&mut self, t_ns: u64, theta: f64) -> PyResult<()> {
        self.get().push(t_ns, theta).map_err(errors::predictor)
    }

    /// θ̂ m samples after the last one, or None until `min_samples` are in.
    fn predict(&mut self, m: usize) -> PyResult<Option<f64>> {
        self.check_m(m)?;
        Ok(self.get().predict(m))
    }

    /// Forgets every sample.
    fn reset(&mut self) {
        self.get().reset()
    }

    /// Predicts m ahead from each row of `windows` (shape (batch, r),
    /// float64, r >= min_samples): the predictor is reset, the row pushed
    /// with stamps `dt_ns` apart, and θ̂(m) taken. Returns shape (batch,).
    /// The predictor is left reset. The GIL is released while it runs.
    #[pyo3(signature = (windows, m, dt_ns = 10_000_000))]
    fn predict_batch<'py>(
        &mut self,
        py: Python<'py>,
        windows: &Bound<'_, PyAny>,
        m: usize,
        dt_ns: u64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.check_m(m)?;
        let (w, shape) = f64_array(windows, "windows", &[Dim::Any, Dim::Any])?;
        let (b, r) = (shape[0], shape[1]);
        if r < self.min_samples {
            return Err(crate::errors::shape_error(format!(
                "windows: rows of {r} samples, {} needs at least {}",
                self.name, self.min_samples
            )));
        }
        let p = self.get();
        let out = py.detach(|| -> telehand_predictor::Result<Vec<f64>> {
            let mut out = Vec::with_capacity(b);
            for row in w.chunks(r.max(1)).take(b) {
                p.reset();
                for (i, &x) in row.iter().enumerate() {
                    p.push(i as u64 * dt_ns, x)?;
                }
                out.push(p.predict(m).unwrap_or(f64::NAN));
            }
            p.reset();
            Ok(out)
        });
        Ok(PyArray1::from_vec(py, out.map_err(errors::predictor)?))
    }

    fn __repr__(&self) -> String {
        format!("Predictor(name={:?}, max_lookahead={})", self.name, self.max_lookahead)
    }
}

type BoxedIntent = Box<dyn telehand_predictor::IntentPredictor + Send>;

/// The three axes' predictor: push θ = [θx, θy, θz], predict θ̂ m samples
/// ahead for all three. Build with `IntentPredictor.load(path)` (a
/// three-channel model: one forward pass for the three axes; a one-channel
/// model: one per axis), `constant_velocity`, `kalman` or `hold` (per axis).
#[pyclass(module = "telehand._telehand")]
pub struct IntentPredictor {
    inner: Mutex<BoxedIntent>,
    name: &'static str,
    max_lookahead: usize,
    min_samples: usize,
}

impl IntentPredictor {
    fn wrap(p: BoxedIntent) -> Self {
        Self { name: p.name(), max_lookahead: p.max_lookahead(), min_samples: p.min_samples(), inner: Mutex::new(p) }
    }
    fn get(&mut self) -> &mut BoxedIntent {
        self.inner.get_mut().unwrap_or_else(|e| e.into_inner())
    }
    fn check_m(&self, m: usize) -> PyResult<()> {
        if m == 0 || m > self.max_lookahead {
            return Err(crate::errors::argument_error(format!(
                "lookahead m = {m}: expected 1..={} for {}",
                self.max_lookahead, self.name
            )));
        }
        Ok(())
    }
}

#[pymethods]
impl IntentPredictor {
    /// Loads a trained model (models/attention_cnn.safetensors,
    /// models/lstm.safetensors). Raises PredictorError naming the file.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let p = py.detach(|| telehand_predictor::load_intent_predictor(&path)).map_err(errors::predictor)?;
        Ok(Self::wrap(p))
    }
    /// Constant velocity from the last `k` samples, per axis.
    #[staticmethod]
    #[pyo3(signature = (k = 2, max_lookahead = 40))]
    fn constant_velocity(k: usize, max_lookahead: usize) -> PyResult<Self> {
        let p = ConstantVelocity::new(k, max_lookahead).map_err(errors::predictor)?;
        Ok(Self::wrap(Box::new(AxisPredictors::replicate(p))))
    }
    /// Kalman filter with a constant-acceleration model, per axis.
    #[staticmethod]
    #[pyo3(signature = (max_lookahead = 40, process_noise = 1e-7, measurement_noise = 1e-6, initial_rate_variance = 1e-2))]
    fn kalman(
        max_lookahead: usize,
        process_noise: f64,
        measurement_noise: f64,
        initial_rate_variance: f64,
    ) -> PyResult<Self> {
        let cfg = KalmanConfig { process_noise, measurement_noise, initial_rate_variance, max_lookahead };
        Ok(Self::wrap(Box::new(AxisPredictors::replicate(Kalman::new(cfg).map_err(errors::predictor)?))))
    }
    /// Holds the last sample, per axis.
    #[staticmethod]
    #[pyo3(signature = (max_lookahead = 40))]
    fn hold(max_lookahead: usize) -> Self {
        Self::wrap(Box::new(AxisPredictors::replicate(Hold::new(max_lookahead))))
    }

    /// The predictor's name ('attention-cnn', 'lstm', 'constant-velocity', ...).
    #[getter]
    fn name(&self) -> &'static str {
        self.name
    }
    /// The largest m `predict` accepts.
    #[getter]
    fn max_lookahead(&self) -> usize {
        self.max_lookahead
    }
    /// Samples needed before `predict` returns a value.
    #[getter]
    fn min_samples(&self) -> usize {
        self.min_samples
    }

    /// Appends a sample θ = [θx, θy, θz] (rad) stamped `t_ns`. Raises
    /// PredictorError for a non-finite component (nothing is recorded).
    fn push(&mut self, t_ns: u64, theta: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut v = [0.0; 3];
        crate::arrays::vector_into(theta, "theta", &mut v)?;
        self.get().push(t_ns, v).map_err(errors::predictor)
    }

    /// θ̂ (3,) m samples after the last one, or None until `min_samples` are in.
    fn predict<'py>(&mut self, py: Python<'py>, m: usize) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        self.check_m(m)?;
        Ok(self.get().predict(m).map(|v| PyArray1::from_slice(py, &v)))
    }

    /// Forgets every sample.
    fn reset(&mut self) {
        self.get().reset()
    }

    /// Predicts m ahead from each window of `windows` (shape (batch, r, 3),
    /// float64, r >= min_samples): the predictor is reset, the window pushed
    /// with stamps `dt_ns` apart, and θ̂(m) taken. Returns shape (batch, 3).
    /// The predictor is left reset. The GIL is released while it runs.
    #[pyo3(signature = (windows, m, dt_ns = 10_000_000))]
    fn predict_batch<'py>(
        &mut self,
        py: Python<'py>,
        windows: &Bound<'_, PyAny>,
        m: usize,
        dt_ns: u64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.check_m(m)?;
        let (w, shape) = f64_array(windows, "windows", &[Dim::Any, Dim::Any, Dim::N(3)])?;
        let (b, r) = (shape[0], shape[1]);
        if r < self.min_samples {
            return Err(crate::errors::shape_error(format!(
                "windows: windows of {r} samples, {} needs at least {}",
                self.name, self.min_samples
            )));
        }
        let p = self.get();
        let out = py.detach(|| -> telehand_predictor::Result<Vec<Vec<f64>>> {
            let mut out = Vec::with_capacity(b);
            for win in w.chunks(3 * r.max(1)).take(b) {
                p.reset();
                for (i, x) in win.chunks_exact(3).enumerate() {
                    p.push(i as u64 * dt_ns, [x[0], x[1], x[2]])?;
                }
                out.push(p.predict(m).map_or(vec![f64::NAN; 3], |v| v.to_vec()));
            }
            p.reset();
            Ok(out)
        });
        let rows = out.map_err(errors::predictor)?;
        PyArray2::from_vec2(py, &rows).map_err(|e| crate::errors::shape_error(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!("IntentPredictor(name={:?}, max_lookahead={})", self.name, self.max_lookahead)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Predictor>()?;
    m.add_class::<IntentPredictor>()?;
    Ok(())
}
