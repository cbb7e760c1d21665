//! The exception hierarchy: one base class, `TelehandError`, and one
//! subclass per kind of failure. Argument errors also derive from the
//! matching built-in (`ShapeError` and `ArgumentError` from `ValueError`,
//! `DTypeError` from `TypeError`) so generic `except ValueError` code
//! still works; those three are made with `type()` at import.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

create_exception!(_telehand, TelehandError, PyException, "Base class of every error raised by telehand.");
create_exception!(
    _telehand,
    ModelError,
    TelehandError,
    "A robot model (URDF) cannot be loaded, or a kinematics call failed."
);
create_exception!(_telehand, GloveError, TelehandError, "The glove source or the dataset export failed.");
create_exception!(_telehand, IntentError, TelehandError, "The intent estimator could not be built.");
create_exception!(
    _telehand,
    SampleRejected,
    IntentError,
    "The intent estimator rejected a glove sample (non-finite, out of range, time going back)."
);
create_exception!(_telehand, PredictorError, TelehandError, "A predictor cannot be loaded or was fed a bad sample.");
create_exception!(_telehand, ControllerError, TelehandError, "The controller, grasp or hand plant failed.");
create_exception!(_telehand, LinkError, TelehandError, "A link-emulator profile is invalid or unknown.");
create_exception!(
    _telehand,
    StageError,
    TelehandError,
    "teleopd's stages cannot be built from the configuration, or one of them failed a step."
);

static SHAPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static DTYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static ARGUMENT: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// A class `name(TelehandError, builtin)`, made by calling `type`.
fn make(py: Python<'_>, name: &str, builtin: Bound<'_, PyType>, doc: &str) -> PyResult<Py<PyType>> {
    let ns = PyDict::new(py);
    ns.set_item("__doc__", doc)?;
    ns.set_item("__module__", "telehand._telehand")?;
    let bases = PyTuple::new(py, [py.get_type::<TelehandError>(), builtin])?;
    let ty = py.import("builtins")?.getattr("type")?.call1((name, bases, ns))?;
    Ok(ty.cast_into::<PyType>()?.unbind())
}

fn raise(cell: &'static PyOnceLock<Py<PyType>>, msg: String) -> PyErr {
    Python::attach(|py| match cell.get(py) {
        Some(t) => PyErr::from_type(t.bind(py).clone(), msg),
        None => TelehandError::new_err(msg),
    })
}

/// `ShapeError(TelehandError, ValueError)`: an array of the wrong shape.
pub fn shape_error(msg: impl Into<String>) -> PyErr {
    raise(&SHAPE, msg.into())
}

/// `DTypeError(TelehandError, TypeError)`: an array of the wrong dtype.
pub fn dtype_error(msg: impl Into<String>) -> PyErr {
    raise(&DTYPE, msg.into())
}

/// `ArgumentError(TelehandError, ValueError)`: a bad argument value.
pub fn argument_error(msg: impl Into<String>) -> PyErr {
    raise(&ARGUMENT, msg.into())
}

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let shape = SHAPE.get_or_try_init(py, || {
        make(py, "ShapeError", py.get_type::<PyValueError>(), "An array argument has the wrong shape or length.")
    })?;
    let dtype = DTYPE.get_or_try_init(py, || {
        make(
            py,
            "DTypeError",
            py.get_type::<PyTypeError>(),
            "An array argument has the wrong dtype (float64 is expected).",
        )
    })?;
    let arg = ARGUMENT.get_or_try_init(py, || {
        make(
            py,
            "ArgumentError",
            py.get_type::<PyValueError>(),
            "An argument has an invalid value (unknown name, out of range, not finite).",
        )
    })?;
    m.add("TelehandError", py.get_type::<TelehandError>())?;
    m.add("ShapeError", shape.bind(py))?;
    m.add("DTypeError", dtype.bind(py))?;
    m.add("ArgumentError", arg.bind(py))?;
    for (name, ty) in [
        ("ModelError", py.get_type::<ModelError>()),
        ("GloveError", py.get_type::<GloveError>()),
        ("IntentError", py.get_type::<IntentError>()),
        ("SampleRejected", py.get_type::<SampleRejected>()),
        ("PredictorError", py.get_type::<PredictorError>()),
        ("ControllerError", py.get_type::<ControllerError>()),
        ("LinkError", py.get_type::<LinkError>()),
        ("StageError", py.get_type::<StageError>()),
    ] {
        m.add(name, ty)?;
    }
    Ok(())
}

/// Error conversions from the crates' error types.
pub fn kin(e: telehand_kinematics::KinematicsError) -> PyErr {
    use telehand_kinematics::KinematicsError as K;
    match e {
        K::DimensionMismatch { .. } => shape_error(e.to_string()),
        K::UnknownName { .. } => argument_error(e.to_string()),
        _ => ModelError::new_err(e.to_string()),
    }
}

pub fn glove(e: telehand_glove::GloveError) -> PyErr {
    GloveError::new_err(e.to_string())
}

pub fn intent(e: telehand_intent::IntentError) -> PyErr {
    use telehand_intent::IntentError as I;
    match e {
        I::NonFinite { .. } | I::OutOfRange { .. } | I::TimeNotIncreasing { .. } => {
            SampleRejected::new_err(e.to_string())
        }
        _ => IntentError::new_err(e.to_string()),
    }
}

pub fn predictor(e: telehand_predictor::PredictorError) -> PyErr {
    PredictorError::new_err(e.to_string())
}

pub fn controller(e: telehand_controller::ControllerError) -> PyErr {
    use telehand_controller::ControllerError as C;
    match e {
        C::DimensionMismatch { .. } => shape_error(e.to_string()),
        C::NonFinite { .. } => argument_error(e.to_string()),
        _ => ControllerError::new_err(e.to_string()),
    }
}

pub fn link(e: telehand_link_emulator::Error) -> PyErr {
    LinkError::new_err(e.to_string())
}

/// A `StageError` with teleopd's message (its configuration errors name the
/// layer and the key).
pub fn stage(msg: String) -> PyErr {
    StageError::new_err(msg)
}
