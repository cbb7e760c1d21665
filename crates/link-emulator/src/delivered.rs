use crate::Nanos;

/// A message copy leaving the channel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Delivered<T> {
    /// The payload (possibly corrupted).
    pub payload: T,
    /// Index of the push that carried it (0, 1, 2, …); a duplicate has its
    /// original's index.
    pub id: u64,
    /// Send time given to [`Channel::push`](crate::Channel::push).
    pub send_time: Nanos,
    /// When it became ready.
    pub delivery_time: Nanos,
    /// This is the extra copy made by duplication.
    pub duplicate: bool,
    /// Ground truth for tests: a bit was flipped. A real receiver cannot
    /// see this and must check a checksum ([`Crc32`](crate::Crc32)).
    pub corrupted: bool,
}

impl<T> Delivered<T> {
    /// delivery − send time.
    pub fn delay(&self) -> Nanos {
        self.delivery_time - self.send_time
    }
}
