/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final
/// XOR 0xFFFFFFFF), the checksum of Ethernet, zip and PNG.
///
/// A thin wrapper of the `crc32fast` crate (SIMD where available), so a
/// receiver can detect the bit flips of [`Profile::corrupt`](crate::Profile::corrupt):
/// CRC-32 detects every error of one, two or three bits in messages up to
/// several kilobytes, and every burst up to 32 bits.
///
/// ```
/// use telehand_link_emulator::Crc32;
/// assert_eq!(Crc32::checksum(b"123456789"), 0xCBF4_3926);
/// let mut c = Crc32::new();
/// c.update(b"1234");
/// c.update(b"56789");
/// assert_eq!(c.finish(), 0xCBF4_3926);
/// ```
#[derive(Debug, Clone, Default)]
pub struct Crc32 {
    hasher: crc32fast::Hasher,
}

impl Crc32 {
    /// A fresh checksum.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds bytes.
    pub fn update(&mut self, bytes: &[u8]) {
        self.hasher.update(bytes);
    }

    /// The checksum of everything fed so far.
    pub fn finish(&self) -> u32 {
        self.hasher.clone().finalize()
    }

    /// The checksum of `bytes`.
    pub fn checksum(bytes: &[u8]) -> u32 {
        crc32fast::hash(bytes)
    }
}
