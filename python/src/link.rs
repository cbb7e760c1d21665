//! The link emulator: one direction of a network channel carrying any
//! Python objects (delay, jitter, loss, duplication, reordering, rate).

use std::collections::HashMap;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use telehand_link_emulator::{Channel as Ch, Corruptible, Nanos, Profile, PushOutcome};

use crate::errors;

/// The payload inside the channel: a key into the Python objects in flight.
#[derive(Clone, Copy)]
struct Key {
    id: u64,
    flipped: bool,
}

impl Corruptible for Key {
    fn bit_len(&self) -> usize {
        64
    }
    fn flip_bit(&mut self, _bit: usize) {
        // A Python object has no bits to flip; the delivery says `corrupted`.
        self.flipped = true;
    }
}

/// One direction of an emulated link, following a profile ('ideal',
/// 'lan', '5g', 'wan-lossy', 'satellite', or a TOML file's path), seeded.
/// Messages are any Python objects; time is an argument (ns).
#[pyclass(module = "telehand._telehand")]
pub struct Channel {
    inner: Ch<Key>,
    objects: HashMap<u64, (Py<PyAny>, u32)>,
    next: u64,
}

#[pymethods]
impl Channel {
    /// `profile`: a built-in name or a TOML file path; `toml`: profile text
    /// instead; `stream`: an independent RNG stream of the same seed (a
    /// two-way Link uses 0 and 1).
    #[new]
    #[pyo3(signature = (profile = "5g", seed = 0, stream = 0, toml = None))]
    fn new(profile: &str, seed: u64, stream: u64, toml: Option<&str>) -> PyResult<Self> {
        let p = match toml {
            Some(t) => Profile::from_toml_str(t),
            None => Profile::by_name_or_path(profile),
        }
        .map_err(errors::link)?;
        Ok(Self { inner: Ch::with_stream(&p, seed, stream).map_err(errors::link)?, objects: HashMap::new(), next: 0 })
    }

    /// The built-in profile names.
    #[staticmethod]
    fn builtin_profiles() -> Vec<&'static str> {
        Profile::builtin_names().collect()
    }

    /// Sends `msg` at `t_ns`. Returns its fate: 'queued', 'duplicated',
    /// 'lost' or 'queue_full'.
    fn push(&mut self, msg: Py<PyAny>, t_ns: u64) -> &'static str {
        let id = self.next;
        self.next += 1;
        match self.inner.push(Key { id, flipped: false }, Nanos(t_ns)) {
            PushOutcome::Queued { duplicate_delivery_time, .. } => {
                let copies = if duplicate_delivery_time.is_some() { 2 } else { 1 };
                self.objects.insert(id, (msg, copies));
                if copies == 2 { "duplicated" } else { "queued" }
            }
            PushOutcome::Lost { .. } => "lost",
            PushOutcome::QueueFull => "queue_full",
            _ => "lost",
        }
    }

    /// Every message due at `now_ns`, in delivery order, as tuples
    /// `(msg, send_ns, delivery_ns, duplicate, corrupted)`.
    fn pop_ready<'py>(&mut self, py: Python<'py>, now_ns: u64) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        let mut got = Vec::new();
        self.inner.pop_ready(Nanos(now_ns), |d| got.push(d));
        for d in got {
            let obj = match self.objects.get_mut(&d.payload.id) {
                Some(entry) => {
                    entry.1 -= 1;
                    let o = entry.0.clone_ref(py);
                    if entry.1 == 0 {
                        self.objects.remove(&d.payload.id);
                    }
                    o
                }
                None => py.None(),
            };
            let t = PyTuple::new(
                py,
                [
                    obj,
                    d.send_time.0.into_pyobject(py)?.into_any().unbind(),
                    d.delivery_time.0.into_pyobject(py)?.into_any().unbind(),
                    pyo3::types::PyBool::new(py, d.duplicate).to_owned().into_any().unbind(),
                    pyo3::types::PyBool::new(py, d.corrupted || d.payload.flipped).to_owned().into_any().unbind(),
                ],
            )?;
            out.append(t)?;
        }
        Ok(out)
    }

    /// The delivery time (ns) of the next message, or None.
    fn next_delivery_ns(&self) -> Option<u64> {
        self.inner.next_delivery_time().map(|n| n.0)
    }

    /// Messages in flight.
    #[getter]
    fn in_flight(&self) -> usize {
        self.inner.in_flight()
    }

    /// The profile's name.
    #[getter]
    fn profile_name(&self) -> String {
        self.inner.profile_name().to_string()
    }

    /// Counters: sent, delivered, lost, duplicated, reordered, corrupted,
    /// dropped_queue_full, delay_mean_ms, delay_std_ms, delay_min_ms, delay_max_ms.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.stats();
        let d = PyDict::new(py);
        d.set_item("sent", s.sent)?;
        d.set_item("delivered", s.delivered)?;
        d.set_item("lost", s.lost())?;
        d.set_item("duplicated", s.duplicated)?;
        d.set_item("reordered", s.reordered)?;
        d.set_item("corrupted", s.corrupted)?;
        d.set_item("dropped_queue_full", s.dropped_queue_full)?;
        d.set_item("delay_mean_ms", s.delay.mean_ms())?;
        d.set_item("delay_std_ms", s.delay.std_ms())?;
        d.set_item("delay_min_ms", s.delay.min_ms())?;
        d.set_item("delay_max_ms", s.delay.max_ms())?;
        Ok(d)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Channel>()?;
    Ok(())
}
