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

/// Predicts the intent θ ∈ R³ (the three rotation axes x, y, z) m samples
/// ahead: what the daemon's master runs. A three-channel model
/// ([`AttentionCnn`](crate::AttentionCnn) or [`Lstm`](crate::Lstm) with
/// `channels = 3`) does it in one forward pass per sample;
/// [`AxisPredictors`](crate::AxisPredictors) does it with one
/// [`Predictor`] per axis (a baseline, or a one-channel model: three
/// passes). [`load_intent_predictor`](crate::load_intent_predictor) picks
/// by the file.
///
/// The contract is [`Predictor`]'s, per sample of three values: `predict(m)`
/// is `None` for `m == 0`, past `max_lookahead()` and until `min_samples()`
/// samples are in; a sample with a non-finite component is refused and
/// nothing of it recorded; `push` and `predict` allocate nothing.
pub trait IntentPredictor {
    /// A short name, e.g. `"attention-cnn"`.
    fn name(&self) -> &'static str;

    /// The largest lookahead `m` this predictor answers.
    fn max_lookahead(&self) -> usize;

    /// Samples needed before the first prediction.
    fn min_samples(&self) -> usize;

    /// Records the sample θ(t) = [θx, θy, θz] taken at `t_ns`.
    fn push(&mut self, t_ns: u64, theta: [f64; 3]) -> Result<()>;

    /// θ̂(t+m) per axis, where t is the latest pushed sample.
    fn predict(&mut self, m: usize) -> Option<[f64; 3]>;

    /// Forgets every pushed sample.
    fn reset(&mut self);
}

impl<P: IntentPredictor + ?Sized> IntentPredictor for Box<P> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn max_lookahead(&self) -> usize {
        (**self).max_lookahead()
    }
    fn min_samples(&self) -> usize {
        (**self).min_samples()
    }
    fn push(&mut self, t_ns: u64, theta: [f64; 3]) -> Result<()> {
        (**self).push(t_ns, theta)
    }
    fn predict(&mut self, m: usize) -> Option<[f64; 3]> {
        (**self).predict(m)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// Refuses a non-finite sample.
pub(crate) fn check_finite(theta: f64) -> Result<()> {
    if theta.is_finite() { Ok(()) } else { Err(crate::PredictorError::NonFiniteInput { value: theta }) }
}
