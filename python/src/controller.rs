//! The hand controller (Algorithm 1 + impedance + grasp forces), grasps
//! and the Rust hand plant.

use std::sync::Mutex;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use telehand_controller as c;
use telehand_kinematics::spatial::log_so3;

use crate::arrays::{se3, se3_to_py, vec_to_py, vector_into};
use crate::errors;
use crate::kinematics::Model;

/// A config struct from an optional dict (keys as in the crate's TOML).
pub fn config_from<T: serde::de::DeserializeOwned + Default>(
    py: Python<'_>,
    what: &str,
    d: Option<&Bound<'_, PyDict>>,
) -> PyResult<T> {
    let Some(d) = d else { return Ok(T::default()) };
    let text: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
    serde_json::from_str(&text).map_err(|e| crate::errors::argument_error(format!("{what}: {e}")))
}

/// A config struct as a dict.
pub fn config_to<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| crate::errors::argument_error(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A held object: shape ('cube' with `side`, 'cylinder' with `radius` and
/// `height`, 'sphere' with `radius`; m), mass (kg) and fingertip friction μ.
#[pyclass(module = "telehand._telehand", frozen)]
#[derive(Clone)]
pub struct ObjectModel {
    pub inner: c::ObjectModel,
}

#[pymethods]
impl ObjectModel {
    #[new]
    #[pyo3(signature = (shape, mass, friction, side = None, radius = None, height = None))]
    fn new(
        shape: &str,
        mass: f64,
        friction: f64,
        side: Option<f64>,
        radius: Option<f64>,
        height: Option<f64>,
    ) -> PyResult<Self> {
        let need =
            |v: Option<f64>, n: &str| v.ok_or_else(|| crate::errors::argument_error(format!("a {shape} needs `{n}`")));
        let s = match shape {
            "cube" => c::ObjectShape::Cube { side: need(side, "side")? },
            "cylinder" => c::ObjectShape::Cylinder { radius: need(radius, "radius")?, height: need(height, "height")? },
            "sphere" => c::ObjectShape::Sphere { radius: need(radius, "radius")? },
            other => {
                return Err(crate::errors::argument_error(format!(
                    "shape {other:?}: expected 'cube', 'cylinder' or 'sphere'"
                )));
            }
        };
        let o = c::ObjectModel::new(s, mass, friction);
        if !o.is_valid() {
            return Err(crate::errors::argument_error(format!("invalid object {o:?}")));
        }
        Ok(Self { inner: o })
    }
    /// The nominal fingertip friction for a material name ('metal', 'plastic', 'wood', 'cardboard', 'rubber').
    #[staticmethod]
    fn friction_for(material: &str) -> f64 {
        c::ObjectModel::friction_for(material)
    }
    /// 'cube', 'cylinder' or 'sphere'.
    #[getter]
    fn shape(&self) -> &'static str {
        match self.inner.shape {
            c::ObjectShape::Cube { .. } => "cube",
            c::ObjectShape::Cylinder { .. } => "cylinder",
            c::ObjectShape::Sphere { .. } => "sphere",
        }
    }
    /// The dimensions: {'side'} / {'radius', 'height'} / {'radius'} (m).
    #[getter]
    fn dimensions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match self.inner.shape {
            c::ObjectShape::Cube { side } => d.set_item("side", side)?,
            c::ObjectShape::Cylinder { radius, height } => {
                d.set_item("radius", radius)?;
                d.set_item("height", height)?;
            }
            c::ObjectShape::Sphere { radius } => d.set_item("radius", radius)?,
        }
        Ok(d)
    }
    /// Mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass
    }
    /// Friction coefficient μ.
    #[getter]
    fn friction(&self) -> f64 {
        self.inner.friction
    }
    /// Rotational inertia about the centre (object frame), shape (3, 3).
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let i = self.inner.inertia();
        let rows: Vec<Vec<f64>> = (0..3).map(|r| (0..3).map(|k| i[(r, k)]).collect()).collect();
        PyArray2::from_vec2(py, &rows).expect("3x3")
    }
    fn __repr__(&self) -> String {
        format!("ObjectModel({}, mass={}, friction={})", self.inner.shape.label(), self.inner.mass, self.inner.friction)
    }
}

/// A grasp: the object, its reference pose in the palm frame, the hand's
/// reference configuration `q_ref` and the fingertip contacts.
#[pyclass(module = "telehand._telehand", frozen)]
#[derive(Clone)]
pub struct Grasp {
    pub inner: c::Grasp,
}

#[pymethods]
impl Grasp {
    /// The default three-finger grasp (thumb, index, middle) of `object`,
    /// by inverse kinematics. Raises ControllerError if a finger cannot reach.
    #[staticmethod]
    fn tripod(py: Python<'_>, model: &Model, object: &ObjectModel) -> PyResult<Self> {
        let m = &model.inner;
        let o = object.inner;
        Ok(Self { inner: py.detach(|| c::Grasp::tripod(m, o)).map_err(errors::controller)? })
    }
    /// The default tripod's spec for `object` as a dict: `object`, `centre`
    /// (m, palm frame), `orientation` (rotation vector), `contacts` (a list of
    /// [finger, direction from the centre]), `tip_radius`, `seed` (q or
    /// None). Edit it and pass it to `Grasp.build`.
    #[staticmethod]
    fn tripod_spec<'py>(py: Python<'py>, object: &ObjectModel) -> PyResult<Bound<'py, PyAny>> {
        config_to(py, &c::GraspSpec::tripod(object.inner))
    }
    /// The spec of the grasp planned for the object's shape
    /// (`GraspSpec::for_shape`, the daemon's `slave.grasp = "by-shape"`: a
    /// wide tripod on a cube, the round-object tripod on a sphere or
    /// cylinder), as `tripod_spec` gives it.
    #[staticmethod]
    fn for_shape_spec<'py>(py: Python<'py>, object: &ObjectModel) -> PyResult<Bound<'py, PyAny>> {
        config_to(py, &c::GraspSpec::for_shape(object.inner))
    }
    /// A grasp from a spec dict (keys as `tripod_spec` gives, all required).
    /// Raises ArgumentError on a malformed spec, ControllerError if a
    /// finger cannot reach its contact.
    #[staticmethod]
    fn build(py: Python<'_>, model: &Model, spec: &Bound<'_, PyDict>) -> PyResult<Self> {
        let text: String = py.import("json")?.call_method1("dumps", (spec,))?.extract()?;
        let spec: c::GraspSpec =
            serde_json::from_str(&text).map_err(|e| errors::argument_error(format!("grasp spec: {e}")))?;
        let m = &model.inner;
        Ok(Self { inner: py.detach(|| c::Grasp::build(m, &spec)).map_err(errors::controller)? })
    }
    /// The object.
    #[getter]
    fn object(&self) -> ObjectModel {
        ObjectModel { inner: self.inner.object }
    }
    /// The object's pose (4x4, palm from object) at `q_ref`.
    #[getter]
    fn reference_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        se3_to_py(py, &self.inner.reference_pose)
    }
    /// The reference configuration, shape (16,).
    #[getter]
    fn q_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.inner.q_ref)
    }
    /// Fingertip sphere radius (m).
    #[getter]
    fn tip_radius(&self) -> f64 {
        self.inner.tip_radius
    }
    /// The fingers in contact, in contact order ('index', 'middle', 'ring', 'thumb').
    #[getter]
    fn fingers(&self) -> Vec<&'static str> {
        self.inner.fingers().map(|f| f.name()).collect()
    }
    /// The contacts in the object frame: a dict with `points`, `normals`
    /// and `tip_centres`, each shape (k, 3).
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let k = self.inner.contacts.len();
        let get = |f: &dyn Fn(&c::Contact) -> [f64; 3]| -> PyResult<Bound<'py, PyArray2<f64>>> {
            let v: Vec<f64> = self.inner.contacts.iter().flat_map(f).collect();
            PyArray1::from_vec(py, v).reshape([k, 3])
        };
        d.set_item("points", get(&|c| c.point.into())?)?;
        d.set_item("normals", get(&|c| c.normal.into())?)?;
        d.set_item("tip_centres", get(&|c| c.tip_centre.into())?)?;
        Ok(d)
    }
}

/// The controller of a hand holding an object: resolved-rate (Algorithm 1)
/// at `resolved_rate.rate_hz`, impedance at `impedance.rate_hz`, grasp
/// forces from a second-order-cone program, and a watchdog. Call `step`
/// at the plant's rate; it runs each part when due.
#[pyclass(module = "telehand._telehand")]
pub struct HandController {
    inner: Mutex<c::HandController>,
    nv: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
}

impl HandController {
    fn get(&mut self) -> &mut c::HandController {
        self.inner.get_mut().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl HandController {
    /// `config`: a dict of ControllerConfig fields to override (sections
    /// `resolved_rate`, `impedance`, `grasp_force`, `watchdog`,
    /// `grasp_forces_enabled`), e.g. {'impedance': {'rate_hz': 1000.0}}.
    #[new]
    #[pyo3(signature = (model, grasp, config = None))]
    fn new(py: Python<'_>, model: &Model, grasp: &Grasp, config: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let cfg: c::ControllerConfig = config_from(py, "config", config)?;
        let (m, g) = (model.inner.clone(), grasp.inner.clone());
        let ctrl = py.detach(|| c::HandController::new(m, g, cfg)).map_err(errors::controller)?;
        let nv = model.inner.nv;
        Ok(Self { inner: Mutex::new(ctrl), nv, q: vec![0.0; nv], qd: vec![0.0; nv] })
    }

    /// The default configuration as a dict.
    #[staticmethod]
    fn default_config(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
        config_to(py, &c::ControllerConfig::default())
    }

    /// The configuration in use, as a dict.
    fn config<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let cfg = self.get().config().clone();
        config_to(py, &cfg)
    }

    /// Sets the object's goal pose (4x4, palm frame) received at `t` (s).
    /// Returns False if the goal was rejected (not finite).
    fn set_goal(&mut self, goal: &Bound<'_, PyAny>, t: f64) -> PyResult<bool> {
        let g = se3(goal, "goal")?;
        Ok(self.get().set_goal(&g, t))
    }

    /// Moves the goal to `goal` (4x4) turning at `rate` (3,) rad/s (fed
    /// forward with resolved_rate.feed_forward) without refreshing the
    /// watchdog: a goal that follows a trajectory between the messages that
    /// deliver it. Returns False before the first set_goal or if not finite.
    fn track(&mut self, goal: &Bound<'_, PyAny>, rate: &Bound<'_, PyAny>) -> PyResult<bool> {
        let g = se3(goal, "goal")?;
        let r = crate::arrays::vector(rate, "rate", 3)?;
        Ok(self.get().track(&g, &nalgebra::Vector3::new(r[0], r[1], r[2])))
    }

    /// One control step at time `t` (s) with the measured joint state
    /// `q`, `qd` (16,) and the measured object pose (4x4, the paper's T).
    /// Returns the joint torques, shape (16,), clamped to the efforts.
    /// The GIL is released while it runs.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        object_pose: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        vector_into(q, "q", &mut self.q)?;
        vector_into(qd, "qd", &mut self.qd)?;
        let pose = se3(object_pose, "object_pose")?;
        let (qv, qdv) = (&self.q, &self.qd);
        let ctrl = self.inner.get_mut().unwrap_or_else(|e| e.into_inner());
        let tau = py.detach(|| ctrl.step(t, qv, qdv, &pose).map(|t| t.to_vec())).map_err(errors::controller)?;
        Ok(PyArray1::from_vec(py, tau))
    }

    /// The desired joint positions, shape (16,).
    #[getter]
    fn q_des<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.get().q_des().to_vec();
        PyArray1::from_vec(py, v)
    }
    /// The desired joint velocities of the last resolved-rate step, shape (16,).
    #[getter]
    fn qd_des<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.get().resolved_rate_output().qd_des.clone();
        PyArray1::from_vec(py, v)
    }
    /// The last torques, shape (16,).
    #[getter]
    fn torque<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.get().torque().to_vec();
        PyArray1::from_vec(py, v)
    }
    /// The orientation error log(Rᵀ R_goal) of the last resolved-rate step (body axes), shape (3,).
    #[getter]
    fn orientation_error<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.get().resolved_rate_output().orientation_error_body;
        vec_to_py(py, v.as_slice())
    }
    /// 'waiting_for_goal', 'tracking' or 'holding'.
    #[getter]
    fn watchdog_state(&mut self) -> &'static str {
        match self.get().watchdog_state() {
            c::WatchdogState::WaitingForGoal => "waiting_for_goal",
            c::WatchdogState::Tracking => "tracking",
            c::WatchdogState::Holding => "holding",
        }
    }
    /// The grip scale (1 = full grip; lower while holding without a goal).
    #[getter]
    fn grip(&mut self) -> f64 {
        self.get().grip()
    }
    /// The number of joints.
    #[getter]
    fn nv(&self) -> usize {
        self.nv
    }
}

/// The Rust hand plant: forward dynamics of the hand at `max_substep`,
/// holding a sticking-contact object.
#[pyclass(module = "telehand._telehand")]
pub struct HandPlant {
    inner: Mutex<c::HandPlant>,
    tau: Vec<f64>,
}

impl HandPlant {
    fn get(&mut self) -> &mut c::HandPlant {
        self.inner.get_mut().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl HandPlant {
    /// A plant starting in `grasp` (at `q_ref`, holding the object), or with
    /// the hand alone at `q0` if `grasp` is None. `config`: PlantConfig
    /// fields as a dict (`max_substep`, `contact_stiffness`, ...).
    #[new]
    #[pyo3(signature = (model, grasp = None, config = None, q0 = None))]
    fn new(
        py: Python<'_>,
        model: &Model,
        grasp: Option<&Grasp>,
        config: Option<&Bound<'_, PyDict>>,
        q0: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let cfg: c::PlantConfig = config_from(py, "config", config)?;
        let m = model.inner.clone();
        let nv = m.nv;
        let plant = match (grasp, q0) {
            (Some(g), _) => c::HandPlant::with_grasp(m, &g.inner, cfg),
            (None, Some(q)) => {
                let q = crate::arrays::vector(q, "q0", nv)?;
                c::HandPlant::new(m, &q, cfg)
            }
            (None, None) => {
                let q = m.neutral_mid_range();
                c::HandPlant::new(m, &q, cfg)
            }
        }
        .map_err(errors::controller)?;
        Ok(Self { inner: Mutex::new(plant), tau: vec![0.0; nv] })
    }

    /// Advances by `dt` (s) under joint torques `tau` (16,). GIL released.
    fn step(&mut self, py: Python<'_>, tau: &Bound<'_, PyAny>, dt: f64) -> PyResult<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(crate::errors::argument_error(format!("dt = {dt}: must be positive")));
        }
        vector_into(tau, "tau", &mut self.tau)?;
        let t = &self.tau;
        let p = self.inner.get_mut().unwrap_or_else(|e| e.into_inner());
        py.detach(|| p.step(t, dt)).map_err(errors::controller)
    }
    /// Joint positions, shape (16,).
    fn q<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.get().q().to_vec();
        PyArray1::from_vec(py, v)
    }
    /// Joint velocities, shape (16,).
    fn v<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.get().v().to_vec();
        PyArray1::from_vec(py, v)
    }
    /// The torques applied in the last step (after clamping), shape (16,).
    fn applied_torque<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.get().applied_torque().to_vec();
        PyArray1::from_vec(py, v)
    }
    /// Simulated time (s).
    #[getter]
    fn time(&mut self) -> f64 {
        self.get().time()
    }
    /// The object's pose (4x4), or None without an object.
    fn object_pose<'py>(&mut self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.get().object_pose().map(|p| se3_to_py(py, &p))
    }
    /// Sets the joint state.
    fn set_state(&mut self, q: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.tau.len();
        let q = crate::arrays::vector(q, "q", n)?;
        let v = crate::arrays::vector(v, "v", n)?;
        self.get().set_state(&q, &v).map_err(errors::controller)
    }
}

/// The rotation vector log(R) (rad) of a rotation matrix (3, 3).
#[pyfunction]
pub fn log3<'py>(py: Python<'py>, r: &Bound<'_, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (v, _) = crate::arrays::f64_array(r, "r", &[crate::arrays::Dim::N(3), crate::arrays::Dim::N(3)])?;
    let m = nalgebra::Matrix3::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
    Ok(vec_to_py(py, log_so3(&m).as_slice()))
}

/// The rotation matrix exp([w]) (3, 3) of a rotation vector w (3,).
#[pyfunction]
pub fn exp3<'py>(py: Python<'py>, w: &Bound<'_, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = crate::arrays::vector(w, "w", 3)?;
    let r = telehand_kinematics::spatial::exp_so3(&nalgebra::Vector3::new(v[0], v[1], v[2]));
    let rows: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| r[(i, j)]).collect()).collect();
    Ok(PyArray2::from_vec2(py, &rows).expect("3x3"))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ObjectModel>()?;
    m.add_class::<Grasp>()?;
    m.add_class::<HandController>()?;
    m.add_class::<HandPlant>()?;
    m.add_function(wrap_pyfunction!(log3, m)?)?;
    m.add_function(wrap_pyfunction!(exp3, m)?)?;
    Ok(())
}
