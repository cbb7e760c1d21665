//! Small RNG helpers shared by the processes (private).

use rand::Rng;

/// Uniform on the open interval (0, 1), 53 bits.
#[inline]
pub(crate) fn open_unit<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// True with probability `p` (exactly never for 0, always for 1).
#[inline]
pub(crate) fn bernoulli<R: Rng + ?Sized>(rng: &mut R, p: f64) -> bool {
    if p <= 0.0 {
        false
    } else if p >= 1.0 {
        true
    } else {
        open_unit(rng) < p
    }
}
