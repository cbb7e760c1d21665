//! Geometric Jacobians of frames.

use nalgebra::{DMatrixViewMut, Vector3};

use crate::data::Data;
use crate::error::{Result, check_len};
use crate::frame::FrameId;
use crate::joint::JointKind;
use crate::model::Model;

/// The frame in which a Jacobian expresses the frame's twist, as in
/// Pinocchio's `ReferenceFrame`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// The spatial twist in world axes, taken at the world origin.
    World,
    /// The frame origin's velocity and the angular velocity, in world axes.
    LocalWorldAligned,
    /// The body twist: the frame origin's velocity and the angular velocity
    /// in the frame's own axes.
    Local,
}

/// The 6 x nv geometric Jacobian `[v; ω] = J q̇` of a frame, from the joint
/// placements of the last [`crate::forward_kinematics`] call (the frame's
/// own placement is computed here, so [`crate::update_frame_placements`]
/// is not needed). Columns of joints that do not move the frame are zero.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: ReferenceFrame,
    mut jacobian: DMatrixViewMut<'_, f64>,
) -> Result<()> {
    check_len("jacobian rows", 6, jacobian.nrows())?;
    check_len("jacobian columns", model.nv, jacobian.ncols())?;
    let of = frame_placement(model, data, frame);
    // Columns of the support get the joint's twist, every other column zero:
    // each written once (supports are sorted by joint index = column + 1).
    let mut next = 0;
    for &j in model.frame_support(frame) {
        let k = model.joints[j].idx_v;
        for c in next..k {
            write_column(&mut jacobian, c, &nalgebra::Vector6::zeros());
        }
        let col = column(model, data, j, reference, &of.translation, &of.rotation);
        write_column(&mut jacobian, k, &col);
        next = k + 1;
    }
    for c in next..model.nv {
        write_column(&mut jacobian, c, &nalgebra::Vector6::zeros());
    }
    Ok(())
}

#[inline(always)]
fn write_column(j: &mut DMatrixViewMut<'_, f64>, c: usize, v: &nalgebra::Vector6<f64>) {
    for r in 0..6 {
        // SAFETY: r < 6 == nrows and c < ncols, both checked by the callers.
        unsafe { *j.get_unchecked_mut((r, c)) = v[r] };
    }
}

/// The 6 x k Jacobian of a frame's serial chain only: column c belongs to
/// joint `model.frame_support(frame)[c]`, so k is the chain length (4 for
/// an Allegro finger).
pub fn frame_chain_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: ReferenceFrame,
    mut jacobian: DMatrixViewMut<'_, f64>,
) -> Result<()> {
    let support = model.frame_support(frame);
    check_len("jacobian rows", 6, jacobian.nrows())?;
    check_len("jacobian columns (chain length)", support.len(), jacobian.ncols())?;
    let of = frame_placement(model, data, frame);
    for (c, &j) in support.iter().enumerate() {
        let col = column(model, data, j, reference, &of.translation, &of.rotation);
        write_column(&mut jacobian, c, &col);
    }
    Ok(())
}

/// A frame's world placement from the joint placements.
#[inline]
fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> crate::spatial::Se3 {
    let f = &model.frames[frame];
    data.omi[f.parent_joint] * f.placement
}

#[inline]
fn column(
    model: &Model,
    data: &Data,
    j: usize,
    reference: ReferenceFrame,
    p_frame: &Vector3<f64>,
    r_frame: &nalgebra::Matrix3<f64>,
) -> nalgebra::Vector6<f64> {
    let oj = &data.omi[j];
    let (axis, revolute) = match model.joints[j].kind {
        JointKind::Revolute { axis } => (axis, true),
        JointKind::Prismatic { axis } => (axis, false),
        JointKind::Universe => return nalgebra::Vector6::zeros(),
    };
    let w = oj.rotation * axis;
    let (lin, ang) = if revolute {
        let lin = match reference {
            ReferenceFrame::World => oj.translation.cross(&w),
            ReferenceFrame::LocalWorldAligned | ReferenceFrame::Local => w.cross(&(p_frame - oj.translation)),
        };
        (lin, w)
    } else {
        (w, Vector3::zeros())
    };
    let (lin, ang) = if reference == ReferenceFrame::Local {
        (r_frame.transpose() * lin, r_frame.transpose() * ang)
    } else {
        (lin, ang)
    };
    nalgebra::Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}
