//! The UDP haptic feedback datagram (version 1), telehand to the glove's
//! SDK. See `docs/haptics.md`.

use telehand_msgs::{FEEDBACK_FINGERS, HapticFeedback, Header};

use crate::datagram::{DatagramError, crc32};

/// First four bytes of every feedback datagram.
pub const FEEDBACK_MAGIC: [u8; 4] = *b"THFB";
/// Format version.
pub const FEEDBACK_VERSION: u8 = 1;
/// Datagram length in bytes.
pub const FEEDBACK_LEN: usize = 68;
/// Flag bit: the values were zeroed (no hand state within the hold time).
pub const FLAG_ZEROED: u8 = 1;
const CRC_AT: usize = FEEDBACK_LEN - 4;

/// Encodes feedback: magic, version, flags, value count, sequence number,
/// render time (ns, telehand's monotonic clock), five values, CRC-32.
pub fn encode_feedback(f: &HapticFeedback) -> [u8; FEEDBACK_LEN] {
    let mut b = [0u8; FEEDBACK_LEN];
    b[0..4].copy_from_slice(&FEEDBACK_MAGIC);
    b[4] = FEEDBACK_VERSION;
    b[5] = if f.zeroed != 0 { FLAG_ZEROED } else { 0 };
    b[6..8].copy_from_slice(&(FEEDBACK_FINGERS as u16).to_le_bytes());
    b[8..16].copy_from_slice(&f.header.seq.to_le_bytes());
    b[16..24].copy_from_slice(&f.header.stamp_ns.to_le_bytes());
    for (i, v) in f.values.iter().enumerate() {
        b[24 + 8 * i..32 + 8 * i].copy_from_slice(&v.to_le_bytes());
    }
    let c = crc32(&b[..CRC_AT]);
    b[CRC_AT..].copy_from_slice(&c.to_le_bytes());
    b
}

/// Decodes and checks a feedback datagram (header, values and the zeroed
/// flag; the state stamp and age are not carried).
pub fn decode_feedback(b: &[u8]) -> Result<HapticFeedback, DatagramError> {
    if b.len() != FEEDBACK_LEN {
        return Err(DatagramError::Length(b.len()));
    }
    if b[0..4] != FEEDBACK_MAGIC {
        return Err(DatagramError::Magic);
    }
    if b[4] != FEEDBACK_VERSION {
        return Err(DatagramError::Version(b[4]));
    }
    let crc = u32::from_le_bytes(b[CRC_AT..].try_into().expect("4 bytes"));
    if crc != crc32(&b[..CRC_AT]) {
        return Err(DatagramError::Checksum);
    }
    let count = u16::from_le_bytes([b[6], b[7]]);
    if count as usize != FEEDBACK_FINGERS {
        return Err(DatagramError::EncoderCount(count));
    }
    let u64_at = |o: usize| u64::from_le_bytes(b[o..o + 8].try_into().expect("8 bytes"));
    let mut values = [0.0; FEEDBACK_FINGERS];
    for (i, v) in values.iter_mut().enumerate() {
        *v = f64::from_le_bytes(b[24 + 8 * i..32 + 8 * i].try_into().expect("8 bytes"));
        if !v.is_finite() {
            return Err(DatagramError::NonFinite(i));
        }
    }
    Ok(HapticFeedback {
        header: Header { seq: u64_at(8), stamp_ns: u64_at(16) },
        values,
        zeroed: u32::from(b[5] & FLAG_ZEROED != 0),
        ..HapticFeedback::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_every_flipped_bit_is_caught() {
        let f = HapticFeedback {
            header: Header { seq: 9, stamp_ns: 123_456_789 },
            values: [0.0, 0.25, 1.0, 0.5, 0.5],
            ..HapticFeedback::default()
        };
        let b = encode_feedback(&f);
        assert_eq!(&b[..4], b"THFB");
        let back = decode_feedback(&b).unwrap();
        assert_eq!((back.header, back.values, back.zeroed), (f.header, f.values, 0));
        for bit in 0..FEEDBACK_LEN * 8 {
            let mut x = b;
            x[bit / 8] ^= 1 << (bit % 8);
            assert!(decode_feedback(&x).is_err(), "bit {bit}");
        }
        let z = HapticFeedback { zeroed: 1, ..f };
        assert_eq!(encode_feedback(&z)[5], FLAG_ZEROED);
        assert_eq!(decode_feedback(&encode_feedback(&z)).unwrap().zeroed, 1);
    }
}
