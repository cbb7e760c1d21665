/// A payload whose bits the channel can flip (corruption) and whose size it
/// can weigh (rate limiting).
///
/// Implemented for byte containers; the daemon implements it for its wire
/// messages. A type with `bit_len() == 0` is never corrupted and costs only
/// the per-packet overhead under a rate limit.
pub trait Corruptible {
    /// Size in bits on the wire.
    fn bit_len(&self) -> usize;
    /// Flips bit `bit` (0 ≤ bit < `bit_len()`): bit `bit % 8` of byte `bit / 8`.
    fn flip_bit(&mut self, bit: usize);
}

impl Corruptible for [u8] {
    fn bit_len(&self) -> usize {
        self.len() * 8
    }
    fn flip_bit(&mut self, bit: usize) {
        self[bit / 8] ^= 1 << (bit % 8);
    }
}

impl Corruptible for Vec<u8> {
    fn bit_len(&self) -> usize {
        self.as_slice().bit_len()
    }
    fn flip_bit(&mut self, bit: usize) {
        self.as_mut_slice().flip_bit(bit)
    }
}

impl Corruptible for Box<[u8]> {
    fn bit_len(&self) -> usize {
        (**self).bit_len()
    }
    fn flip_bit(&mut self, bit: usize) {
        (**self).flip_bit(bit)
    }
}

impl<const N: usize> Corruptible for [u8; N] {
    fn bit_len(&self) -> usize {
        N * 8
    }
    fn flip_bit(&mut self, bit: usize) {
        self.as_mut_slice().flip_bit(bit)
    }
}

/// Nothing to corrupt, nothing to weigh (for tests of timing only).
impl Corruptible for () {
    fn bit_len(&self) -> usize {
        0
    }
    fn flip_bit(&mut self, _bit: usize) {}
}

/// Message id only: 64 bits that can be flipped.
impl Corruptible for u64 {
    fn bit_len(&self) -> usize {
        64
    }
    fn flip_bit(&mut self, bit: usize) {
        *self ^= 1 << (bit % 64);
    }
}
