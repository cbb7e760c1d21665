//! The UDP glove datagram format (version 1). See `docs/glove-udp.md`.

use telehand_msgs::{GLOVE_ENCODERS, GloveSample, Header};

/// First four bytes of every datagram.
pub const MAGIC: [u8; 4] = *b"THGL";
/// Format version.
pub const VERSION: u8 = 1;
/// Datagram length in bytes.
pub const DATAGRAM_LEN: usize = 116;
/// Offset of the CRC-32 (the bytes before it are checksummed).
const CRC_AT: usize = DATAGRAM_LEN - 4;

/// Why a datagram was dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DatagramError {
    /// Not [`DATAGRAM_LEN`] bytes.
    #[error("length {0}, expected 116")]
    Length(usize),
    /// Does not start with `THGL`.
    #[error("bad magic")]
    Magic,
    /// A version this build does not read.
    #[error("version {0}, expected 1")]
    Version(u8),
    /// The encoder count field is not 11.
    #[error("encoder count {0}, expected 11")]
    EncoderCount(u16),
    /// CRC-32 mismatch.
    #[error("checksum mismatch")]
    Checksum,
    /// A NaN or infinite encoder value.
    #[error("encoder {0} is not finite")]
    NonFinite(usize),
}

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final
/// xor 0xFFFFFFFF): the zlib / `binascii.crc32` checksum.
pub fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// Encodes a sample as a version-1 datagram (ground truth and task are
/// not carried: a real glove has none).
pub fn encode_datagram(s: &GloveSample) -> [u8; DATAGRAM_LEN] {
    let mut b = [0u8; DATAGRAM_LEN];
    b[0..4].copy_from_slice(&MAGIC);
    b[4] = VERSION;
    b[5] = 0; // flags, reserved
    b[6..8].copy_from_slice(&(GLOVE_ENCODERS as u16).to_le_bytes());
    b[8..16].copy_from_slice(&s.header.seq.to_le_bytes());
    b[16..24].copy_from_slice(&s.header.stamp_ns.to_le_bytes());
    for (i, e) in s.encoders.iter().enumerate() {
        b[24 + 8 * i..32 + 8 * i].copy_from_slice(&e.to_le_bytes());
    }
    let c = crc32(&b[..CRC_AT]);
    b[CRC_AT..].copy_from_slice(&c.to_le_bytes());
    b
}

/// Decodes and checks a datagram.
pub fn decode_datagram(b: &[u8]) -> Result<GloveSample, DatagramError> {
    if b.len() != DATAGRAM_LEN {
        return Err(DatagramError::Length(b.len()));
    }
    if b[0..4] != MAGIC {
        return Err(DatagramError::Magic);
    }
    if b[4] != VERSION {
        return Err(DatagramError::Version(b[4]));
    }
    let crc = u32::from_le_bytes(b[CRC_AT..].try_into().expect("4 bytes"));
    if crc != crc32(&b[..CRC_AT]) {
        return Err(DatagramError::Checksum);
    }
    let count = u16::from_le_bytes([b[6], b[7]]);
    if count as usize != GLOVE_ENCODERS {
        return Err(DatagramError::EncoderCount(count));
    }
    let u64_at = |o: usize| u64::from_le_bytes(b[o..o + 8].try_into().expect("8 bytes"));
    let mut encoders = [0.0; GLOVE_ENCODERS];
    for (i, e) in encoders.iter_mut().enumerate() {
        *e = f64::from_le_bytes(b[24 + 8 * i..32 + 8 * i].try_into().expect("8 bytes"));
        if !e.is_finite() {
            return Err(DatagramError::NonFinite(i));
        }
    }
    Ok(GloveSample {
        header: Header { seq: u64_at(8), stamp_ns: u64_at(16) },
        encoders,
        truth_rotation: [0.0; 3],
        has_truth: 0,
        task: 0,
    })
}
