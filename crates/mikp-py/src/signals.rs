//! Ctrl-C and callback errors while the core computes with the GIL released.
//!
//! Python runs its signal handlers only when the main thread executes bytecode, which it does
//! not while a long solve holds it in Rust. The core polls an [`Interrupt`] instead, on the
//! calling thread: the hook takes the GIL briefly and runs `PyErr_CheckSignals` (which acts on
//! the main thread only), so a `KeyboardInterrupt` raised by the handler stops the computation
//! (within one [`Interrupt::PERIOD`] on the calling thread, or at the end of a wave of
//! parallel starts) and is re-raised to the caller. Work that runs on the pool alone (a batch)
//! is watched from the calling thread by [`Stop::watch`].

use mikp_core::problem::Interrupt;
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// The Python error that stopped (or should stop) one computation, and the core's stop flag.
#[derive(Clone)]
pub(crate) struct Stop {
    error: Arc<Mutex<Option<PyErr>>>,
    interrupt: Interrupt,
}

fn record(slot: &Mutex<Option<PyErr>>, e: PyErr) {
    slot.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
}

impl Stop {
    /// A stop for a computation called from this thread: the core asks Python's signal
    /// handlers on this thread (the main thread is where they act).
    pub(crate) fn new() -> Self {
        let error = Arc::new(Mutex::new(None));
        let slot = error.clone();
        let interrupt = Interrupt::new(move || match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                record(&slot, e);
                true
            }
        });
        Stop { error, interrupt }
    }

    /// The core's view: stops once a signal handler raised or [`Stop::fail`] was called.
    pub(crate) fn interrupt(&self) -> Interrupt {
        self.interrupt.clone()
    }

    /// Records `e` (the first error wins) so that the computation stops and `e` is raised.
    pub(crate) fn fail(&self, e: PyErr) {
        record(&self.error, e);
        self.interrupt.trigger();
    }

    /// Runs `work` on a helper thread with the GIL released while this thread watches for
    /// Ctrl-C: for work that never runs on this thread (a batch spread over the thread pool),
    /// since Python acts on signals on the main thread only. `tick` runs on this thread, with
    /// the GIL, at each look and once at the end (a progress bar); an error it raises stops
    /// the work and is raised.
    pub(crate) fn watch<T: Send>(
        &self,
        py: Python<'_>,
        work: impl FnOnce() -> T + Send,
        tick: &(dyn Fn(Python<'_>) -> PyResult<()> + Sync),
    ) -> T {
        py.detach(|| {
            std::thread::scope(|s| {
                let (tx, rx) = std::sync::mpsc::channel();
                let worker = s.spawn(move || {
                    // The receiver outlives the worker; a failed send cannot happen.
                    let _ = tx.send(work());
                });
                loop {
                    match rx.recv_timeout(Interrupt::PERIOD) {
                        Ok(out) => {
                            if let Err(e) = Python::attach(tick) {
                                self.fail(e);
                            }
                            return out;
                        }
                        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                            if let Err(e) = Python::attach(|py| py.check_signals().and_then(|()| tick(py))) {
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

    /// `result`, unless an error was recorded: then that error.
    pub(crate) fn finish<T>(self, result: PyResult<T>) -> PyResult<T> {
        match self.error.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(e) => Err(e),
            None => result,
        }
    }
}

/// Where a long computation runs while the GIL is released.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Runs {
    /// On the calling thread, which also polls Ctrl-C through the core's [`Interrupt`].
    Here,
    /// On the thread pool alone (a batch): a helper thread runs it while the calling thread
    /// watches for Ctrl-C ([`Stop::watch`]).
    OnPool,
}

/// The one way a long call enters the core (as polars' `enter_polars`): raises a signal that
/// arrived before the call, releases the GIL, lets `work` poll Ctrl-C (and callback errors)
/// through the [`Interrupt`] it is given, turns a panic into a `MikpError` and a core error
/// into its Python exception, and raises the recorded Python error (KeyboardInterrupt, a
/// callback's exception) in place of the result when there is one.
pub(crate) fn enter<T: Send>(
    py: Python<'_>,
    runs: Runs,
    work: impl FnOnce(&Stop) -> mikp_core::Result<T> + Send,
) -> PyResult<T> {
    enter_watched(py, runs, &|_| Ok(()), work)
}

/// [`enter`] that also runs `tick` on the calling thread while work on the pool runs
/// ([`Stop::watch`]; for [`Runs::Here`] it is not called).
pub(crate) fn enter_watched<T: Send>(
    py: Python<'_>,
    runs: Runs,
    tick: &(dyn Fn(Python<'_>) -> PyResult<()> + Sync),
    work: impl FnOnce(&Stop) -> mikp_core::Result<T> + Send,
) -> PyResult<T> {
    crate::errors::guard(|| {
        py.check_signals()?;
        let stop = Stop::new();
        let result = match runs {
            Runs::Here => py.detach(|| work(&stop)),
            Runs::OnPool => stop.watch(py, || work(&stop), tick),
        };
        stop.finish(result.map_err(|e| crate::errors::PyMikpError::from(e).into()))
    })
}

/// The `(done, total)` callable of a `progress=` keyword (`None`, `False`, `True` for a tqdm
/// bar, or a callable), made by `mikp._progress.callback`: the Python package owns the bar.
pub(crate) fn progress_callback(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    desc: &str,
    unit: &str,
) -> PyResult<Option<Py<PyAny>>> {
    let Some(progress) = progress.filter(|p| !p.is_none()) else { return Ok(None) };
    let made = py.import("mikp._progress")?.getattr("callback")?.call1((progress, desc, unit))?;
    Ok((!made.is_none()).then(|| made.unbind()))
}

/// Ends a bar [`progress_callback`] made for `progress=True` (a caller's own callable is left
/// alone), whether the work finished or stopped.
pub(crate) fn close_progress(py: Python<'_>, callback: Option<&Py<PyAny>>) -> PyResult<()> {
    let Some(cb) = callback else { return Ok(()) };
    let bar = py.import("mikp._progress")?.getattr("Bar")?;
    if cb.bind(py).is_instance(&bar)? {
        cb.call_method0(py, "close")?;
    }
    Ok(())
}
