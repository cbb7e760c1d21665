//! The hot path allocates nothing: FK, frame placements, Jacobians, RNEA,
//! CRBA, gravity, forward dynamics and damped least squares, counted by a
//! global allocator wrapper in this test binary.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::DMatrix;
use telehand_kinematics::linalg::DampedLeastSquares;
use telehand_kinematics::prelude::*;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// Only the measuring thread's allocations count, not the test harness's.
thread_local! {
    static MEASURED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if MEASURED.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn hot_path_does_not_allocate() {
    MEASURED.with(|m| m.set(true));
    let model =
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf")).unwrap();
    let mut data = Data::new(&model);
    let q = model.neutral_mid_range();
    let v = vec![0.3; model.nv];
    let a = vec![-0.2; model.nv];
    let tips: Vec<_> =
        ["index_tip", "middle_tip", "ring_tip", "thumb_tip"].iter().map(|t| model.frame_id(t).unwrap()).collect();
    let mut j = DMatrix::zeros(24, model.nv);
    let mut dls = DampedLeastSquares::new(12, model.nv);
    let b = [0.01; 12];
    let mut x = vec![0.0; model.nv];

    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..10 {
        frames_forward_kinematics(&model, &mut data, &q).unwrap();
        for (k, &tip) in tips.iter().enumerate() {
            frame_jacobian(&model, &data, tip, ReferenceFrame::LocalWorldAligned, j.rows_mut(6 * k, 6)).unwrap();
        }
        rnea(&model, &mut data, &q, &v, &a).unwrap();
        crba(&model, &mut data, &q).unwrap();
        compute_generalized_gravity(&model, &mut data, &q).unwrap();
        forward_dynamics(&model, &mut data, &q, &v, &a).unwrap();
        dls.solve(j.rows(0, 12), &b, 0.01, &mut x).unwrap();
        // An error path allocates nothing either.
        assert!(rnea(&model, &mut data, &q[1..], &v, &a).is_err());
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "the hot path allocated {} times", after - before);
}
