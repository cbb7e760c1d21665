//! `IntentEstimator::step` does not allocate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use telehand_intent::{EstimatorConfig, GLOVE_NEUTRAL, Integration, IntentEstimator};
use telehand_msgs::{GloveSample, Header};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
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
    for integration in [Integration::Paper, Integration::So3] {
        let cfg = EstimatorConfig { integration, rotation_only: false, ..Default::default() };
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
