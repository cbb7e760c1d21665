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

/// `[(name, offset, size)]` of a wire type's fields, in memory order,
/// checked to tile the type exactly (no padding, none left out).
macro_rules! fields {
    ($py:expr, $d:expr, $t:ident, [$($f:ident),* $(,)?]) => {{
        let v = <telehand_msgs::$t>::default();
        let mut fields: Vec<(&str, usize, usize)> =
            vec![$((stringify!($f), std::mem::offset_of!(telehand_msgs::$t, $f), std::mem::size_of_val(&v.$f))),*];
        fields.sort_by_key(|f| f.1);
        let mut end = 0;
        for (name, offset, size) in &fields {
            if *offset != end {
                return Err(pyo3::exceptions::PyAssertionError::new_err(format!(
                    "{}: {name} at {offset}, expected {end} (a field left out of message_layouts?)",
                    stringify!($t)
                )));
            }
            end = offset + size;
        }
        if end != std::mem::size_of::<telehand_msgs::$t>() {
            return Err(pyo3::exceptions::PyAssertionError::new_err(format!(
                "{}: fields end at {end} of {} bytes",
                stringify!($t),
                std::mem::size_of::<telehand_msgs::$t>()
            )));
        }
        $d.set_item(stringify!($t), fields)?;
    }};
}

/// The field layout of every wire type: `{type: [(field, offset, size)]}`
/// in memory order, from the Rust structs (`offset_of!`), so mirrors in
/// other languages can be checked field by field.
#[pyfunction]
pub fn message_layouts(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    fields!(py, d, Header, [seq, stamp_ns]);
    fields!(py, d, PoseMsg, [position, orientation]);
    fields!(py, d, GloveSample, [header, encoders, truth_rotation, has_truth, task]);
    fields!(
        py,
        d,
        Intent,
        [
            header,
            glove_seq,
            lookahead_ns,
            estimated,
            predicted,
            theta,
            theta_predicted,
            lookahead_steps,
            is_predicted,
            omega,
            horizon,
            horizon_period_ns,
            horizon_len,
            reserved
        ]
    );
    fields!(py, d, HandCommand, [header, intent_seq, tau, q_des, qd_des, mode, reserved]);
    fields!(
        py,
        d,
        HandState,
        [
            header,
            intent_seq,
            q,
            qd,
            tau,
            object,
            object_rotation,
            intent_stamp_ns,
            intent_held_ns,
            response_lag_ns,
            goal_lookahead_ns,
            contact_normal_n,
            feedback
        ]
    );
    fields!(py, d, Heartbeat, [header, stage, pid]);
    fields!(
        py,
        d,
        StageStats,
        [
            header,
            iterations,
            deadline_misses,
            rejected,
            mean_step_ns,
            max_step_ns,
            latency_p50_ms,
            latency_p99_ms,
            error_rms_rad,
            tracking_rms_rad,
            lookahead,
            stage,
            input_malformed,
            input_stale,
            input_out_of_order,
            start_blocked_rad,
            start_blocked_joint,
            reserved,
            feedback_rendered,
            feedback_zeroed,
            feedback_peak,
            response_lag_ms,
            goal_lookahead_ms
        ]
    );
    fields!(py, d, HapticFeedback, [header, state_stamp_ns, age_ns, values, zeroed, reserved]);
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
    m.add_function(wrap_pyfunction!(message_layouts, m)?)?;
    m.add("HAND_JOINTS", telehand_msgs::HAND_JOINTS)?;
    m.add("GLOVE_ENCODERS", telehand_msgs::GLOVE_ENCODERS)?;
    m.add("FEEDBACK_FINGERS", telehand_msgs::FEEDBACK_FINGERS)?;
    Ok(())
}
