//! The one place where messages become bytes and back.

use bytemuck::Pod;

/// A decoding failure.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum WireError {
    /// The buffer's length is not the message's size.
    #[error("{type_name}: expected {expected} bytes, got {got}")]
    Length {
        /// The message type.
        type_name: &'static str,
        /// Its size.
        expected: usize,
        /// The buffer's length.
        got: usize,
    },
}

/// Byte encoding of a wire type: its in-memory `#[repr(C)]` layout, little
/// endian on every platform telehand runs on.
pub trait Wire: Pod {
    /// A short stable name (also the iceoryx2 type name and the MCAP schema
    /// name).
    const NAME: &'static str;

    /// The message as bytes (no copy).
    fn to_bytes(&self) -> &[u8] {
        bytemuck::bytes_of(self)
    }

    /// A message from bytes of exactly its size (any alignment).
    fn from_bytes(bytes: &[u8]) -> Result<Self, WireError> {
        if bytes.len() != std::mem::size_of::<Self>() {
            return Err(WireError::Length {
                type_name: Self::NAME,
                expected: std::mem::size_of::<Self>(),
                got: bytes.len(),
            });
        }
        Ok(bytemuck::pod_read_unaligned(bytes))
    }
}
