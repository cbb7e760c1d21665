//! A fixed-capacity ring buffer of the latest samples (private).

/// The last `cap` samples, oldest first on read. Allocates only in `new`.
#[derive(Clone, Debug)]
pub(crate) struct History {
    buf: Vec<f64>,
    head: usize,
    len: usize,
}

impl History {
    pub(crate) fn new(cap: usize) -> Self {
        Self { buf: vec![0.0; cap.max(1)], head: 0, len: 0 }
    }

    pub(crate) fn push(&mut self, x: f64) {
        self.buf[self.head] = x;
        self.head = (self.head + 1) % self.buf.len();
        self.len = (self.len + 1).min(self.buf.len());
    }

    pub(crate) fn is_full(&self) -> bool {
        self.len == self.buf.len()
    }

    pub(crate) fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// The `k`-th latest sample (0 = newest); `k < len()`.
    pub(crate) fn back(&self, k: usize) -> f64 {
        let n = self.buf.len();
        self.buf[(self.head + n - 1 - k) % n]
    }

    /// Writes the full window, oldest first, into `out` (`out.len() == cap`).
    pub(crate) fn copy_to(&self, out: &mut [f64]) {
        let n = self.buf.len();
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.buf[(self.head + i) % n];
        }
    }
}
