//! `push` and `predict` allocate nothing, for every predictor (a counting
//! global allocator; its own test binary so other tests cannot interfere,
//! and it counts only the measuring thread's allocations, so the test
//! harness's own threads cannot either).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use telehand_predictor::{
    AttentionCnn, AxisPredictors, ConstantVelocity, Hold, IntentPredictor, Kalman, Lstm, Predictor,
};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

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
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn no_allocation_per_call() {
    MEASURED.with(|m| m.set(true));
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/per-axis");
    let mut all: Vec<Box<dyn Predictor>> = vec![
        Box::new(Hold::default()),
        Box::new(ConstantVelocity::new(4, 20).unwrap()),
        Box::new(Kalman::default()),
        Box::new(AttentionCnn::from_file(dir.join("attention_cnn.safetensors")).unwrap()),
        Box::new(Lstm::from_file(dir.join("lstm.safetensors")).unwrap()),
    ];
    let mut axes = AxisPredictors::replicate(Kalman::default());
    for p in &mut all {
        let before = ALLOCS.load(Ordering::SeqCst);
        let mut acc = 0.0;
        for i in 0..200u64 {
            p.push(i * 10_000_000, (i as f64 * 0.03).sin()).unwrap();
            for m in 1..=20 {
                acc += p.predict(m).unwrap_or(0.0);
            }
            let _ = p.push(0, f64::NAN);
        }
        p.reset();
        let n = ALLOCS.load(Ordering::SeqCst) - before;
        assert_eq!(n, 0, "{}: {n} allocations (acc {acc})", p.name());
    }
    let before = ALLOCS.load(Ordering::SeqCst);
    for i in 0..100u64 {
        axes.push(i, [0.1, 0.2, 0.3]).unwrap();
        let _ = axes.predict(5);
    }
    assert_eq!(ALLOCS.load(Ordering::SeqCst) - before, 0, "AxisPredictors allocated");
    // the three-axis models (one pass for the three), every kernel this CPU has
    let dir = dir.join("..");
    let mut three: Vec<Box<dyn IntentPredictor>> =
        vec![Box::new(Lstm::from_file(dir.join("lstm.safetensors")).unwrap())];
    for kernel in ["avx512-shipped-shape", "avx2-fma-shipped-shape", "generic"] {
        let mut m = AttentionCnn::from_file(dir.join("attention_cnn.safetensors")).unwrap();
        if m.use_kernel(kernel) {
            three.push(Box::new(m));
        }
    }
    for p in &mut three {
        let before = ALLOCS.load(Ordering::SeqCst);
        let mut acc = 0.0;
        for i in 0..100u64 {
            let x = (i as f64 * 0.03).sin();
            p.push(i * 10_000_000, [x, -x, 0.5 * x]).unwrap();
            for m in 1..=p.max_lookahead() {
                acc += p.predict(m).map_or(0.0, |v| v[0]);
            }
            let _ = p.push(0, [0.0, f64::NAN, 0.0]);
        }
        p.reset();
        let n = ALLOCS.load(Ordering::SeqCst) - before;
        assert_eq!(n, 0, "{} (3 axes): {n} allocations (acc {acc})", p.name());
    }
}
