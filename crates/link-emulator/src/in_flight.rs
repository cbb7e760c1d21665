//! The in-flight queue (private): a min-heap keyed by (delivery time,
//! sequence) or, when delivery is FIFO, a deque.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

use crate::Nanos;

#[derive(Debug, Clone)]
pub(crate) struct Entry<T> {
    pub(crate) time: Nanos,
    pub(crate) seq: u64,
    pub(crate) id: u64,
    pub(crate) send_time: Nanos,
    pub(crate) duplicate: bool,
    pub(crate) corrupted: bool,
    pub(crate) payload: T,
}

/// Heap key, reversed so that `BinaryHeap` (a max-heap) pops the earliest;
/// the payload stays put in the slab, only this 24-byte key moves.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) struct Key {
    time: Nanos,
    seq: u64,
    slot: u32,
}

impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> Ordering {
        (o.time, o.seq).cmp(&(self.time, self.seq))
    }
}

/// Keys in a heap, entries in a slab with a free list (no allocation once
/// the slab has grown to the peak number in flight).
pub(crate) struct Heap<T> {
    keys: BinaryHeap<Key>,
    slab: Vec<Option<Entry<T>>>,
    free: Vec<u32>,
}

pub(crate) enum InFlight<T> {
    Heap(Heap<T>),
    Fifo(VecDeque<Entry<T>>),
}

impl<T> InFlight<T> {
    pub(crate) fn new(fifo: bool, capacity: usize) -> Self {
        if fifo {
            InFlight::Fifo(VecDeque::with_capacity(capacity))
        } else {
            InFlight::Heap(Heap {
                keys: BinaryHeap::with_capacity(capacity),
                slab: Vec::with_capacity(capacity),
                free: Vec::with_capacity(capacity),
            })
        }
    }

    pub(crate) fn len(&self) -> usize {
        match self {
            InFlight::Heap(h) => h.keys.len(),
            InFlight::Fifo(q) => q.len(),
        }
    }

    /// In FIFO mode the caller guarantees non-decreasing times.
    #[inline]
    pub(crate) fn push(&mut self, e: Entry<T>) {
        match self {
            InFlight::Heap(h) => {
                let key = |slot| Key { time: e.time, seq: e.seq, slot };
                let k = match h.free.pop() {
                    Some(slot) => {
                        let k = key(slot);
                        h.slab[slot as usize] = Some(e);
                        k
                    }
                    None => {
                        let k = key(h.slab.len() as u32);
                        h.slab.push(Some(e));
                        k
                    }
                };
                h.keys.push(k);
            }
            InFlight::Fifo(q) => {
                debug_assert!(q.back().is_none_or(|b| b.time <= e.time));
                q.push_back(e)
            }
        }
    }

    #[inline]
    pub(crate) fn peek_time(&self) -> Option<Nanos> {
        match self {
            InFlight::Heap(h) => h.keys.peek().map(|k| k.time),
            InFlight::Fifo(q) => q.front().map(|e| e.time),
        }
    }

    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Entry<T>> {
        match self {
            InFlight::Heap(h) => {
                let k = h.keys.pop()?;
                h.free.push(k.slot);
                h.slab[k.slot as usize].take()
            }
            InFlight::Fifo(q) => q.pop_front(),
        }
    }
}
