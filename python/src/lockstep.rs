//! The daemon's own stages from Python: teleopd's master, link and slave
//! (`teleopd::lockstep::Lockstep`, what `teleopd sim` runs) one plant
//! period at a time on a simulated clock, with the plant outside (MuJoCo in
//! `telehand.sim.pipeline`): the slave's commands come out, the measured
//! hand state goes in on the plant-state service, as between the slave and
//! `python -m telehand.sim.plant`.

use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use telehand_msgs::{GloveSample, HandCommand, HandState, HapticFeedback, Header, Intent, PoseMsg, services};
use teleopd::config::{Config, GloveSourceKind, Stage};
use teleopd::lockstep::Lockstep as Inner;
use teleopd::pipeline::GloveInput;
use teleopd::runner::{Msg, Recorded};

use crate::arrays::{vec_to_py, vector_into};
use crate::errors;

/// Merges `overlay` into `base`: tables key by key, any other value
/// (arrays included) replaces the base's, as teleopd's `--config` does
/// over the embedded default.
fn merge(base: &mut toml::Table, overlay: toml::Table) {
    for (k, v) in overlay {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The daemon's configuration from TOML layers over its embedded default,
/// each an `(origin, text)` pair, later layers winning key by key; with
/// the layers' origins joined, which name them in errors.
fn layered_config(layers: &[(String, String)]) -> PyResult<(Config, String)> {
    let mut merged = toml::Table::new();
    for (origin, text) in layers {
        let t: toml::Table = toml::from_str(text).map_err(|e| errors::stage(format!("{origin}: {e}")))?;
        merge(&mut merged, t);
    }
    let origin = if layers.is_empty() {
        "<embedded default>".to_string()
    } else {
        layers.iter().map(|l| l.0.as_str()).collect::<Vec<_>>().join(" + ")
    };
    let text = toml::to_string(&merged).map_err(|e| errors::stage(format!("{origin}: {e}")))?;
    let config = Config::from_overlay_str(&text, &origin).map_err(|e| errors::stage(format!("{e:#}")))?;
    Ok((config, origin))
}

/// The configuration a [`Lockstep`] built from `layers` runs, every key
/// resolved (the embedded default's where no layer sets it), as a dict.
#[pyfunction]
fn daemon_config(py: Python<'_>, layers: Vec<(String, String)>) -> PyResult<Bound<'_, PyAny>> {
    crate::controller::config_to(py, &layered_config(&layers)?.0)
}

/// teleopd's master, link and slave in one thread on a simulated clock
/// (`teleopd sim`'s loop), stepped one plant period at a time. Built from
/// TOML layers over the daemon's embedded default configuration, each an
/// `(origin, text)` pair, later layers winning key by key (the origin
/// names the layer in errors). With `slave.plant = "external"` the plant
/// is the caller's: feed the slave the measured state with `measured`
/// after applying the commands `step` returns.
#[pyclass(module = "telehand._telehand", unsendable)]
pub struct Lockstep {
    inner: Inner,
    period_ns: u64,
    external: bool,
    finished: bool,
    state_seq: u64,
}

#[pymethods]
impl Lockstep {
    #[new]
    fn new(layers: Vec<(String, String)>) -> PyResult<Self> {
        let (config, origin) = layered_config(&layers)?;
        if config.master.glove_source != GloveSourceKind::Synthetic {
            return Err(errors::stage(format!(
                "{origin}: master.glove_source must be \"synthetic\" on the simulated clock"
            )));
        }
        let inner =
            Inner::new(&config, GloveInput::Synthetic).map_err(|e| errors::stage(format!("{origin}: {e:#}")))?;
        Ok(Self {
            external: inner.slave().has_external_plant(),
            inner,
            period_ns: (1e9 / config.slave.plant_hz).round() as u64,
            finished: false,
            state_seq: 0,
        })
    }

    /// The simulated clock's now (ns); it starts at 1 s.
    #[getter]
    fn now_ns(&self) -> u64 {
        self.inner.now()
    }

    /// The plant period (ns): what each `step` moves the clock on by.
    #[getter]
    fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Whether the slave's plant is the caller's (`slave.plant = "external"`).
    #[getter]
    fn external_plant(&self) -> bool {
        self.external
    }

    /// One plant period: the master's, the link's and the slave's turns at
    /// `now_ns`, then the clock moves on by `period_ns`. Returns every
    /// message the stages sent, in order, as `(service, fields)` (the wire
    /// type's fields by name, arrays as numpy float64), or None once the
    /// synthetic operator's input has run out.
    fn step<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyList>>> {
        if self.finished {
            return Ok(None);
        }
        let mut sent: Vec<Recorded> = Vec::new();
        let more = self
            .inner
            .step(|r| {
                sent.push(*r);
                Ok(())
            })
            .map_err(|e| errors::stage(format!("{e:#}")))?;
        self.finished = !more;
        let out = PyList::empty(py);
        for r in &sent {
            out.append(PyTuple::new(py, [r.service.into_pyobject(py)?.into_any(), fields(py, &r.msg)?.into_any()])?)?;
        }
        Ok(if more || !sent.is_empty() { Some(out) } else { None })
    }

    /// The external plant's measured state now, for the slave (as the plant
    /// process sends it on the plant-state service): joint positions,
    /// velocities and torques (16 each), the object's position (3, m) and
    /// orientation (4, quaternion x, y, z, w) in the palm frame, its
    /// rotation vector since the grasp (3, rad), the fingertips' normal
    /// forces (4, N, index, middle, ring, thumb), and the intent last
    /// applied. Stamped and arriving at `now_ns`; the slave reads it at its
    /// next turn.
    #[pyo3(signature = (q, qd, tau, position, orientation, object_rotation, contact_normal_n, intent_seq = 0))]
    #[allow(clippy::too_many_arguments)]
    fn measured(
        &mut self,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        tau: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        orientation: &Bound<'_, PyAny>,
        object_rotation: &Bound<'_, PyAny>,
        contact_normal_n: &Bound<'_, PyAny>,
        intent_seq: u64,
    ) -> PyResult<()> {
        let mut s = HandState {
            header: Header { seq: self.state_seq, stamp_ns: self.inner.now() },
            intent_seq,
            ..HandState::default()
        };
        vector_into(q, "q", &mut s.q)?;
        vector_into(qd, "qd", &mut s.qd)?;
        vector_into(tau, "tau", &mut s.tau)?;
        let mut object = PoseMsg::default();
        vector_into(position, "position", &mut object.position)?;
        vector_into(orientation, "orientation", &mut object.orientation)?;
        s.object = object;
        vector_into(object_rotation, "object_rotation", &mut s.object_rotation)?;
        vector_into(contact_normal_n, "contact_normal_n", &mut s.contact_normal_n)?;
        self.state_seq += 1;
        self.inner.deliver(Stage::Slave, services::PLANT_STATE, Msg::HandState(s));
        Ok(())
    }

    /// The slave's goal in force: the object rotation (3, rad, rotation
    /// vector in the palm frame) it is taking the object to.
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec_to_py(py, &self.inner.slave().goal_theta())
    }

    /// The run's figures as `teleopd sim` reports them (teleopd's
    /// `report::Summary`): pairs (p50, p99) as tuples.
    fn summary<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.summary();
        let d = PyDict::new(py);
        d.set_item("seconds", s.seconds)?;
        d.set_item("intents_sent", s.intents_sent)?;
        d.set_item("master_rejected", s.master_rejected)?;
        d.set_item("prediction_rms_rad", s.prediction_rms_rad)?;
        d.set_item("tracking_rms_rad", s.tracking_rms_rad)?;
        d.set_item("tracking_p99_rad", s.tracking_p99_rad)?;
        d.set_item("round_trip_ms", s.round_trip_ms)?;
        d.set_item("lookahead", s.lookahead)?;
        d.set_item("link_delay_ms", s.link_delay_ms)?;
        d.set_item("link_lost", s.link_lost)?;
        d.set_item("link_corrupted", s.link_corrupted)?;
        d.set_item("slave_applied", s.slave_applied)?;
        d.set_item("slave_rejected", s.slave_rejected)?;
        d.set_item("slave_held_at_reach", s.slave_held_at_reach)?;
        d.set_item("slave_latency_ms", s.slave_latency_ms)?;
        d.set_item("goal_error_rms_rad", s.goal_error_rms_rad)?;
        d.set_item("response_lag_ms", s.response_lag_ms.0)?;
        d.set_item("response_lag_measured", s.response_lag_ms.1)?;
        d.set_item("goal_lookahead_ms", s.goal_lookahead_ms)?;
        Ok(d)
    }

    /// The link's counters toward the robot (intents), as `Channel.stats`.
    fn link_stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.link().stats_to_robot();
        let d = PyDict::new(py);
        d.set_item("sent", s.sent)?;
        d.set_item("delivered", s.delivered)?;
        d.set_item("lost", s.lost())?;
        d.set_item("duplicated", s.duplicated)?;
        d.set_item("reordered", s.reordered)?;
        d.set_item("corrupted", s.corrupted)?;
        d.set_item("dropped_queue_full", s.dropped_queue_full)?;
        d.set_item("delay_mean_ms", s.delay.mean_ms())?;
        d.set_item("delay_std_ms", s.delay.std_ms())?;
        d.set_item("delay_min_ms", s.delay.min_ms())?;
        d.set_item("delay_max_ms", s.delay.max_ms())?;
        Ok(d)
    }
}

/// A message's fields by name.
fn fields<'py>(py: Python<'py>, msg: &Msg) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let header = |d: &Bound<'py, PyDict>, h: &Header| -> PyResult<()> {
        d.set_item("seq", h.seq)?;
        d.set_item("stamp_ns", h.stamp_ns)
    };
    match msg {
        Msg::Glove(GloveSample { header: h, encoders, truth_rotation, has_truth, task }) => {
            header(&d, h)?;
            d.set_item("encoders", vec_to_py(py, encoders))?;
            d.set_item("truth_rotation", vec_to_py(py, truth_rotation))?;
            d.set_item("has_truth", *has_truth != 0)?;
            d.set_item("task", *task)?;
        }
        Msg::Intent(i) => {
            let Intent { header: h, glove_seq, lookahead_ns, theta, theta_predicted, omega, .. } = i;
            header(&d, h)?;
            d.set_item("glove_seq", *glove_seq)?;
            d.set_item("lookahead_ns", *lookahead_ns)?;
            d.set_item("lookahead_steps", i.lookahead_steps)?;
            d.set_item("is_predicted", i.is_predicted != 0)?;
            d.set_item("theta", vec_to_py(py, theta))?;
            d.set_item("theta_predicted", vec_to_py(py, theta_predicted))?;
            d.set_item("omega", vec_to_py(py, omega))?;
            let n = (i.horizon_len as usize).min(i.horizon.len());
            let flat: Vec<f64> = i.horizon[..n].iter().flatten().copied().collect();
            let horizon = numpy::PyArray1::from_vec(py, flat).reshape([n, 3])?;
            d.set_item("horizon", horizon)?;
            d.set_item("horizon_period_ns", i.horizon_period_ns)?;
        }
        Msg::Command(HandCommand { header: h, intent_seq, tau, q_des, qd_des, mode, .. }) => {
            header(&d, h)?;
            d.set_item("intent_seq", *intent_seq)?;
            d.set_item("tau", vec_to_py(py, tau))?;
            d.set_item("q_des", vec_to_py(py, q_des))?;
            d.set_item("qd_des", vec_to_py(py, qd_des))?;
            d.set_item("mode", *mode)?;
        }
        Msg::HandState(s) => {
            header(&d, &s.header)?;
            d.set_item("intent_seq", s.intent_seq)?;
            d.set_item("q", vec_to_py(py, &s.q))?;
            d.set_item("qd", vec_to_py(py, &s.qd))?;
            d.set_item("tau", vec_to_py(py, &s.tau))?;
            d.set_item("position", vec_to_py(py, &s.object.position))?;
            d.set_item("orientation", vec_to_py(py, &s.object.orientation))?;
            d.set_item("object_rotation", vec_to_py(py, &s.object_rotation))?;
            d.set_item("intent_stamp_ns", s.intent_stamp_ns)?;
            d.set_item("intent_held_ns", s.intent_held_ns)?;
            d.set_item("response_lag_ns", s.response_lag_ns)?;
            d.set_item("goal_lookahead_ns", s.goal_lookahead_ns)?;
            d.set_item("contact_normal_n", vec_to_py(py, &s.contact_normal_n))?;
            d.set_item("feedback", vec_to_py(py, &s.feedback))?;
        }
        Msg::Feedback(HapticFeedback { header: h, state_stamp_ns, age_ns, values, zeroed, .. }) => {
            header(&d, h)?;
            d.set_item("state_stamp_ns", *state_stamp_ns)?;
            d.set_item("age_ns", *age_ns)?;
            d.set_item("values", vec_to_py(py, values))?;
            d.set_item("zeroed", *zeroed != 0)?;
        }
    }
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Lockstep>()?;
    m.add_function(wrap_pyfunction!(daemon_config, m)?)?;
    Ok(())
}
