//! A wire message with its CRC-32, as it crosses the emulated link.

use telehand_link_emulator::{Corruptible, Crc32};
use telehand_msgs::Wire;

/// A message and the CRC-32 of its bytes, computed by the sender. The
/// link emulator may flip bits anywhere in both; the receiver recomputes
/// the CRC and drops a frame that does not match.
#[derive(Clone, Copy, Debug)]
pub struct Framed<T: Wire> {
    msg: T,
    crc: u32,
}

impl<T: Wire> Framed<T> {
    /// Frames a message.
    pub fn new(msg: T) -> Self {
        Self { msg, crc: Crc32::checksum(msg.to_bytes()) }
    }

    /// The message if its CRC still matches.
    pub fn open(&self) -> Option<T> {
        (Crc32::checksum(self.msg.to_bytes()) == self.crc).then_some(self.msg)
    }
}

impl<T: Wire> Corruptible for Framed<T> {
    fn bit_len(&self) -> usize {
        (std::mem::size_of::<T>() + 4) * 8
    }

    fn flip_bit(&mut self, bit: usize) {
        let n = std::mem::size_of::<T>() * 8;
        if bit < n {
            bytemuck::bytes_of_mut(&mut self.msg).flip_bit(bit);
        } else {
            self.crc ^= 1 << ((bit - n) % 32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use telehand_msgs::Intent;

    #[test]
    fn every_single_bit_flip_is_detected() {
        let mut i = Intent::default();
        i.header.seq = 9;
        i.theta = [0.1, -0.2, 0.3];
        let f = Framed::new(i);
        assert_eq!(f.open(), Some(i));
        for bit in 0..f.bit_len() {
            let mut g = f;
            g.flip_bit(bit);
            assert_eq!(g.open(), None, "bit {bit}");
        }
    }
}
