//! Forward kinematics of joints and frames.

use crate::data::Data;
use crate::error::{Result, check_len};
use crate::model::Model;

/// Places every joint in the world for configuration `q` (fills `data.omi`
/// and `data.limi`).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    check_len("q", model.nq, q.len())?;
    for i in 1..model.njoints() {
        let joint = &model.joints[i];
        let limi = joint.placement * joint.transform(q[joint.idx_v]);
        data.limi[i] = limi;
        data.omi[i] = data.omi[joint.parent] * limi;
    }
    Ok(())
}

/// Places every frame in the world from the joint placements of the last
/// [`forward_kinematics`] call (fills `data.omf`).
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for (f, frame) in model.frames.iter().enumerate() {
        data.omf[f] = data.omi[frame.parent_joint] * frame.placement;
    }
}

/// [`forward_kinematics`] then [`update_frame_placements`]: the world pose of
/// every joint and frame.
pub fn frames_forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    forward_kinematics(model, data, q)?;
    update_frame_placements(model, data);
    Ok(())
}
