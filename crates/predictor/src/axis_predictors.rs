//! One predictor per axis.

use crate::{IntentPredictor, Predictor, Result};

/// Three predictors of the same kind, one per rotation axis (x, y, z), fed
/// together: an [`IntentPredictor`] from per-axis ones (the baselines, and
/// one-channel models: one forward pass per axis).
#[derive(Clone, Debug)]
pub struct AxisPredictors<P> {
    axes: [P; 3],
}

impl<P: Predictor> AxisPredictors<P> {
    /// From one predictor per axis.
    pub fn new(axes: [P; 3]) -> Self {
        Self { axes }
    }

    /// Three copies of `p` (for a loaded model: the file is read once; the
    /// attention-CNN's copies share its hand-vectorised weights).
    pub fn replicate(p: P) -> Self
    where
        P: Clone,
    {
        Self { axes: [p.clone(), p.clone(), p] }
    }

    /// Pushes θ(t) for all three axes. If any component is non-finite none
    /// is recorded (the axes stay in step) and the error is returned.
    pub fn push(&mut self, t_ns: u64, theta: [f64; 3]) -> Result<()> {
        for v in theta {
            crate::predictor::check_finite(v)?;
        }
        for (p, v) in self.axes.iter_mut().zip(theta) {
            p.push(t_ns, v)?;
        }
        Ok(())
    }

    /// θ̂(t+m) per axis, or `None` if any axis has none.
    pub fn predict(&mut self, m: usize) -> Option<[f64; 3]> {
        let [a, b, c] = &mut self.axes;
        Some([a.predict(m)?, b.predict(m)?, c.predict(m)?])
    }

    /// Resets all three.
    pub fn reset(&mut self) {
        self.axes.iter_mut().for_each(|p| p.reset());
    }

    /// The predictor of axis `i` (0 = x, 1 = y, 2 = z).
    pub fn axis(&self, i: usize) -> &P {
        &self.axes[i]
    }

    /// The largest lookahead all axes answer.
    pub fn max_lookahead(&self) -> usize {
        self.axes.iter().map(|p| p.max_lookahead()).min().unwrap_or(0)
    }
}

impl<P: Predictor> IntentPredictor for AxisPredictors<P> {
    fn name(&self) -> &'static str {
        self.axes[0].name()
    }
    fn max_lookahead(&self) -> usize {
        AxisPredictors::max_lookahead(self)
    }
    fn min_samples(&self) -> usize {
        self.axes.iter().map(|p| p.min_samples()).max().unwrap_or(0)
    }
    fn push(&mut self, t_ns: u64, theta: [f64; 3]) -> Result<()> {
        AxisPredictors::push(self, t_ns, theta)
    }
    fn predict(&mut self, m: usize) -> Option<[f64; 3]> {
        AxisPredictors::predict(self, m)
    }
    fn reset(&mut self) {
        AxisPredictors::reset(self)
    }
}
