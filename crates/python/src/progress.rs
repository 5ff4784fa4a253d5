//! Progress of a computation reported to a Python callable
//! `callback(done, total)`, at most every 1 % of the work (and at the
//! end), from the engine's worker threads, which take the GIL for the
//! call. The first exception the callback raises is kept and re-raised
//! when the computation returns; the callback is not called after it.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use hyrecro_core::progress::Progress;
use pyo3::prelude::*;

/// A [`Progress`] that calls a Python callable.
pub(crate) struct Callback {
    callback: Py<PyAny>,
    total: AtomicU64,
    done: AtomicU64,
    reported: AtomicU64,
    failure: Mutex<Option<PyErr>>,
}

impl Callback {
    pub(crate) fn new(callback: Py<PyAny>) -> Self {
        Callback {
            callback,
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            reported: AtomicU64::new(0),
            failure: Mutex::new(None),
        }
    }

    fn call(&self, done: u64) {
        let mut failure = self.failure.lock().expect("not poisoned");
        if failure.is_some() {
            return;
        }
        let total = self.total.load(Ordering::Relaxed);
        Python::attach(|py| {
            if let Err(e) = self.callback.call1(py, (done, total)) {
                *failure = Some(e);
            }
        });
    }

    /// The callback's first exception, if any.
    pub(crate) fn into_result(self) -> PyResult<()> {
        match self.failure.into_inner().expect("not poisoned") {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl Progress for Callback {
    fn start(&self, _what: &str, total: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(0, Ordering::Relaxed);
        self.reported.store(0, Ordering::Relaxed);
        self.call(0);
    }

    fn advance(&self, done: u64) {
        let now = self.done.fetch_add(done, Ordering::Relaxed) + done;
        let step = (self.total.load(Ordering::Relaxed) / 100).max(1);
        let last = self.reported.load(Ordering::Relaxed);
        if now >= last + step
            && self
                .reported
                .compare_exchange(last, now, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            self.call(now);
        }
    }

    fn finish(&self) {
        let total = self.total.load(Ordering::Relaxed);
        self.call(self.done.load(Ordering::Relaxed).max(total));
    }
}
