/// Running count, mean, variance, minimum and maximum (Welford), in ns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunningStats {
    count: u64,
    mean: f64,
    m2: f64,
    min: u64,
    max: u64,
}

impl RunningStats {
    /// Adds one value.
    #[inline]
    pub fn push(&mut self, x_ns: u64) {
        self.count += 1;
        if self.count == 1 {
            self.min = x_ns;
            self.max = x_ns;
        } else {
            self.min = self.min.min(x_ns);
            self.max = self.max.max(x_ns);
        }
        let x = x_ns as f64;
        let d = x - self.mean;
        self.mean += d / self.count as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Number of values.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Mean in ms (0 when empty).
    pub fn mean_ms(&self) -> f64 {
        self.mean * 1e-6
    }

    /// Sample standard deviation in ms (0 with fewer than two values).
    pub fn std_ms(&self) -> f64 {
        if self.count < 2 { 0.0 } else { (self.m2 / (self.count - 1) as f64).sqrt() * 1e-6 }
    }

    /// Smallest value in ms (0 when empty).
    pub fn min_ms(&self) -> f64 {
        self.min as f64 * 1e-6
    }

    /// Largest value in ms (0 when empty).
    pub fn max_ms(&self) -> f64 {
        self.max as f64 * 1e-6
    }
}
