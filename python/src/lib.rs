//! `telehand._telehand`: the Python bindings of the telehand crates
//! (pyo3 + numpy). The pure-Python package `telehand` re-exports them;
//! see `python/telehand/_telehand.pyi` for the typed API and
//! `docs/bindings.md` for a tour.
//!
//! Conventions: numpy float64 arrays in and out, shapes checked
//! (`ShapeError`), dtypes checked (`DTypeError`), every error a subclass
//! of `TelehandError`; time is an argument (s for the controller and
//! plant, ns for samples and the link); the GIL is released in calls that
//! run long (model and grasp building, batches, controller and plant steps).

mod arrays;
mod controller;
mod errors;
mod glove;
mod intent;
mod kinematics;
mod link;
mod lockstep;
mod msgs;
mod predictor;

use pyo3::prelude::*;

#[pymodule]
fn _telehand(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    kinematics::register(m)?;
    glove::register(m)?;
    intent::register(m)?;
    predictor::register(m)?;
    controller::register(m)?;
    link::register(m)?;
    lockstep::register(m)?;
    msgs::register(m)?;
    Ok(())
}
