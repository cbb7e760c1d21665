//! `IntentEstimator::step` does not allocate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use telehand_intent::{ContactModel, EstimatorConfig, GLOVE_NEUTRAL, Integration, IntentEstimator};
use telehand_msgs::{GloveSample, Header};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// Only the measuring thread's allocations count, not the test harness's.
thread_local! {
    static MEASURED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if MEASURED.try_with(Cell::get).unwrap_or(false) {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn step_does_not_allocate() {
    MEASURED.with(|m| m.set(true));
    for (integration, contacts) in [
        (Integration::Paper, ContactModel::Paper),
        (Integration::So3, ContactModel::Paper),
        (Integration::Paper, ContactModel::Glove),
    ] {
        let cfg = EstimatorConfig { integration, contacts, rotation_only: false, ..Default::default() };
        let mut est = IntentEstimator::dexmo_allegro(cfg).unwrap();
        let mut s = GloveSample { encoders: GLOVE_NEUTRAL, ..Default::default() };
        let before = ALLOCS.load(Ordering::SeqCst);
        for k in 0..1000u64 {
            s.header = Header { seq: k, stamp_ns: k * 10_000_000 };
            s.encoders[1] = 0.7 + 0.1 * (k as f64 * 0.01).sin();
            s.encoders[9] = 0.35 + 0.1 * (k as f64 * 0.013).cos();
            let _ = est.step(&s).unwrap();
            let _ = est.estimate().to_intent(k);
        }
        // Rejections do not allocate either.
        s.encoders[0] = f64::NAN;
        let _ = est.step(&s);
        assert_eq!(ALLOCS.load(Ordering::SeqCst) - before, 0, "{integration:?}");
    }
}
