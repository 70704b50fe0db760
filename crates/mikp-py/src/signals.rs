//! Ctrl-C and callback errors while the core computes with the GIL released.
//!
//! Python runs its signal handlers only when the main thread executes bytecode, which it does
//! not while a long solve holds it in Rust. The core polls an [`Interrupt`] instead: the hook
//! takes the GIL briefly and runs `PyErr_CheckSignals` (which acts on the main thread only),
//! so a `KeyboardInterrupt` raised by the handler stops the computation within one
//! [`Interrupt::PERIOD`] and is re-raised to the caller.

use mikp_core::solve::Interrupt;
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// The Python error that stopped (or should stop) one computation.
#[derive(Clone, Default)]
pub(crate) struct Stop(Arc<Mutex<Option<PyErr>>>);

impl Stop {
    /// A hook for the core: true once a signal handler raised or [`Stop::fail`] was called.
    pub(crate) fn interrupt(&self) -> Interrupt {
        let stop = self.clone();
        Interrupt::new(move || {
            if stop.failed() {
                return true;
            }
            match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(e) => {
                    stop.fail(e);
                    true
                }
            }
        })
    }

    /// Records `e` (the first error wins) so that the computation stops and `e` is raised.
    pub(crate) fn fail(&self, e: PyErr) {
        let mut slot = self.0.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
    }

    /// Runs `work` on a helper thread with the GIL released while this thread watches for
    /// Ctrl-C: for work that never runs on this thread (a batch spread over the thread pool),
    /// since Python acts on signals on the main thread only.
    pub(crate) fn watch<T: Send>(&self, py: Python<'_>, work: impl FnOnce() -> T + Send) -> T {
        py.detach(|| {
            std::thread::scope(|s| {
                let (tx, rx) = std::sync::mpsc::channel();
                let worker = s.spawn(move || {
                    // The receiver outlives the worker; a failed send cannot happen.
                    let _ = tx.send(work());
                });
                loop {
                    match rx.recv_timeout(Interrupt::PERIOD) {
                        Ok(out) => return out,
                        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                self.fail(e);
                            }
                        }
                        // The worker panicked: let the panic continue on this thread.
                        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                            std::panic::resume_unwind(worker.join().expect_err("the worker sent nothing"))
                        }
                    }
                }
            })
        })
    }

    fn failed(&self) -> bool {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).is_some()
    }

    /// `result`, unless an error was recorded: then that error.
    pub(crate) fn finish<T>(self, result: PyResult<T>) -> PyResult<T> {
        match self.0.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(e) => Err(e),
            None => result,
        }
    }
}
