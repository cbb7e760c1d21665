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

/// Reversed order so that `BinaryHeap` (a max-heap) pops the earliest.
pub(crate) struct HeapEntry<T>(Entry<T>);

impl<T> PartialEq for HeapEntry<T> {
    fn eq(&self, o: &Self) -> bool {
        (self.0.time, self.0.seq) == (o.0.time, o.0.seq)
    }
}
impl<T> Eq for HeapEntry<T> {}
impl<T> PartialOrd for HeapEntry<T> {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl<T> Ord for HeapEntry<T> {
    fn cmp(&self, o: &Self) -> Ordering {
        (o.0.time, o.0.seq).cmp(&(self.0.time, self.0.seq))
    }
}

pub(crate) enum InFlight<T> {
    Heap(BinaryHeap<HeapEntry<T>>),
    Fifo(VecDeque<Entry<T>>),
}

impl<T> InFlight<T> {
    pub(crate) fn new(fifo: bool, capacity: usize) -> Self {
        if fifo {
            InFlight::Fifo(VecDeque::with_capacity(capacity))
        } else {
            InFlight::Heap(BinaryHeap::with_capacity(capacity))
        }
    }

    pub(crate) fn len(&self) -> usize {
        match self {
            InFlight::Heap(h) => h.len(),
            InFlight::Fifo(q) => q.len(),
        }
    }

    /// In FIFO mode the caller guarantees non-decreasing times.
    #[inline]
    pub(crate) fn push(&mut self, e: Entry<T>) {
        match self {
            InFlight::Heap(h) => h.push(HeapEntry(e)),
            InFlight::Fifo(q) => {
                debug_assert!(q.back().is_none_or(|b| b.time <= e.time));
                q.push_back(e)
            }
        }
    }

    #[inline]
    pub(crate) fn peek_time(&self) -> Option<Nanos> {
        match self {
            InFlight::Heap(h) => h.peek().map(|e| e.0.time),
            InFlight::Fifo(q) => q.front().map(|e| e.time),
        }
    }

    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Entry<T>> {
        match self {
            InFlight::Heap(h) => h.pop().map(|e| e.0),
            InFlight::Fifo(q) => q.pop_front(),
        }
    }
}
