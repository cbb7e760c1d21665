//! The `Predictor` trait.

use crate::Result;

/// Predicts one scalar signal (θ about one axis) m samples ahead.
///
/// Feed every sample with [`push`](Predictor::push), oldest first, then ask
/// [`predict`](Predictor::predict). Lookahead is counted in samples of the
/// pushed signal (the glove rate, 100 Hz: m = 10 is 100 ms).
///
/// Contract (checked for every implementation by `tests/conformance.rs`):
/// * `predict(m)` is `None` for `m == 0`, for `m > max_lookahead()`, and
///   until `min_samples()` samples have been pushed since creation or
///   [`reset`](Predictor::reset); otherwise `Some` finite value.
/// * A non-finite sample is refused with
///   [`PredictorError::NonFiniteInput`](crate::PredictorError::NonFiniteInput)
///   and leaves the state as it was.
/// * `push` and `predict` allocate nothing.
/// * Timestamps `t_ns` are the sample times (monotonic ns). The predictors
///   here work in sample steps and assume a uniform rate; they keep the
///   timestamp only for callers and future gap handling.
pub trait Predictor {
    /// A short name, e.g. `"attention-cnn"`.
    fn name(&self) -> &'static str;

    /// The largest lookahead `m` this predictor answers.
    fn max_lookahead(&self) -> usize;

    /// Samples needed before the first prediction.
    fn min_samples(&self) -> usize;

    /// Records the sample θ(t) taken at `t_ns`.
    fn push(&mut self, t_ns: u64, theta: f64) -> Result<()>;

    /// θ̂(t+m), where t is the latest pushed sample.
    fn predict(&mut self, m: usize) -> Option<f64>;

    /// Forgets every pushed sample.
    fn reset(&mut self);

    /// A copy behind a box, with this one's state: how a caller holding
    /// `Box<dyn Predictor>` makes one predictor per axis from one loaded
    /// model (the attention CNN's copies share its hand-vectorised weights).
    fn clone_boxed(&self) -> Box<dyn Predictor + Send>;
}

impl<P: Predictor + ?Sized> Predictor for Box<P> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn max_lookahead(&self) -> usize {
        (**self).max_lookahead()
    }
    fn min_samples(&self) -> usize {
        (**self).min_samples()
    }
    fn push(&mut self, t_ns: u64, theta: f64) -> Result<()> {
        (**self).push(t_ns, theta)
    }
    fn predict(&mut self, m: usize) -> Option<f64> {
        (**self).predict(m)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn clone_boxed(&self) -> Box<dyn Predictor + Send> {
        (**self).clone_boxed()
    }
}

/// Refuses a non-finite sample.
pub(crate) fn check_finite(theta: f64) -> Result<()> {
    if theta.is_finite() { Ok(()) } else { Err(crate::PredictorError::NonFiniteInput { value: theta }) }
}
