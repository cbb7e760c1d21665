//! Wire-type facts: service names and message sizes.

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The iceoryx2 service names of the daemon, keyed by constant name.
#[pyfunction]
pub fn service_names(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use telehand_msgs::services as s;
    let d = PyDict::new(py);
    for (k, v) in [
        ("GLOVE", s::GLOVE),
        ("INTENT_TX", s::INTENT_TX),
        ("INTENT_RX", s::INTENT_RX),
        ("HAND_COMMAND", s::HAND_COMMAND),
        ("HAND_STATE_TX", s::HAND_STATE_TX),
        ("HAND_STATE_RX", s::HAND_STATE_RX),
        ("PLANT_STATE", s::PLANT_STATE),
        ("HEARTBEAT", s::HEARTBEAT),
        ("STAGE_STATS", s::STAGE_STATS),
    ] {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// The byte sizes of the #[repr(C)] wire types.
#[pyfunction]
pub fn message_sizes(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use std::mem::size_of;
    use telehand_msgs as m;
    let d = PyDict::new(py);
    d.set_item("GloveSample", size_of::<m::GloveSample>())?;
    d.set_item("Intent", size_of::<m::Intent>())?;
    d.set_item("HandCommand", size_of::<m::HandCommand>())?;
    d.set_item("HandState", size_of::<m::HandState>())?;
    d.set_item("Heartbeat", size_of::<m::Heartbeat>())?;
    d.set_item("StageStats", size_of::<m::StageStats>())?;
    d.set_item("HapticFeedback", size_of::<m::HapticFeedback>())?;
    Ok(d)
}

/// The iceoryx2 type names of the wire types (`telehand/<Type>`), which
/// peers in other languages must give their payload types.
#[pyfunction]
pub fn message_type_names(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use telehand_msgs::{self as m, Wire};
    let d = PyDict::new(py);
    d.set_item("GloveSample", m::GloveSample::NAME)?;
    d.set_item("Intent", m::Intent::NAME)?;
    d.set_item("HandCommand", m::HandCommand::NAME)?;
    d.set_item("HandState", m::HandState::NAME)?;
    d.set_item("Heartbeat", m::Heartbeat::NAME)?;
    d.set_item("StageStats", m::StageStats::NAME)?;
    d.set_item("HapticFeedback", m::HapticFeedback::NAME)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(service_names, m)?)?;
    m.add_function(wrap_pyfunction!(message_sizes, m)?)?;
    m.add_function(wrap_pyfunction!(message_type_names, m)?)?;
    m.add("HAND_JOINTS", telehand_msgs::HAND_JOINTS)?;
    m.add("GLOVE_ENCODERS", telehand_msgs::GLOVE_ENCODERS)?;
    m.add("FEEDBACK_FINGERS", telehand_msgs::FEEDBACK_FINGERS)?;
    Ok(())
}
