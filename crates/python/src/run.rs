//! The engine's work with the GIL released, so that other Python threads (a
//! `ThreadPoolExecutor`'s) run meanwhile, and a panic becomes `meshseg.InternalError`.
//!
//! A long call ([`cancellable`]) runs the work on a worker thread. The calling thread waits
//! for it with the GIL released, waking every [`POLL`] and whenever the work reports
//! progress; each time it takes the GIL, hands the latest fraction to the Python callback
//! and runs `Python::check_signals`, which raises `KeyboardInterrupt` after Ctrl-C (Python
//! runs signal handlers on the main thread only, so this is where Ctrl-C is seen).
//!
//! On an exception (Ctrl-C, or one the callback raised) it sets the work's cancel flag,
//! gives the work [`GRACE`] to stop, and raises the exception. The engine checks the flag
//! between splits, and one split of a large mesh can take seconds: a worker still running
//! then is left to stop at its next check on its own. It owns everything it uses (the mesh
//! behind an `Arc`, its own parameters) and builds its result in its own memory, which is
//! dropped with it, so nothing half-done is ever seen from Python.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::prelude::*;

use crate::InternalError;
use crate::convert;
use crate::engine::{self, Failure};

/// How often the waiting thread looks for Ctrl-C when no progress comes.
const POLL: Duration = Duration::from_millis(20);

/// How long a cancelled call waits for the work to stop before it raises all the same.
const GRACE: Duration = Duration::from_millis(200);

/// Runs `work` with the GIL released on this thread; errors and panics become Python
/// exceptions.
pub fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> engine::Result<T> + Send,
) -> PyResult<T> {
    match py.detach(|| engine::guarded(work)) {
        Ok(result) => result.map_err(convert::error),
        Err(panic) => Err(InternalError::new_err(panic)),
    }
}

/// Runs `work(cancel, report)` on a worker thread while this one relays `report`'s
/// fractions to `progress` and watches for Ctrl-C (see the module docs).
pub fn cancellable<T: Send + 'static>(
    py: Python<'_>,
    progress: Option<Bound<'_, PyAny>>,
    work: impl FnOnce(&AtomicBool, &mut dyn FnMut(f32)) -> engine::Result<T> + Send + 'static,
) -> PyResult<T> {
    let cancel = Arc::new(AtomicBool::new(false));
    let (sender, mut receiver) = mpsc::channel::<f32>();
    let (done_sender, done) = mpsc::channel();
    let flag = cancel.clone();
    let spawned = std::thread::Builder::new()
        .name("meshseg".into())
        .spawn(move || {
            let outcome = engine::guarded(move || {
                let mut report = |fraction: f32| {
                    // Nobody listens once the call has raised: the fraction is dropped.
                    let _ = sender.send(fraction);
                };
                work(&flag, &mut report)
            });
            let _ = done_sender.send(outcome);
        });
    if let Err(e) = spawned {
        return Err(InternalError::new_err(format!(
            "cannot start a worker thread: {e}"
        )));
    }
    let mut delivered = f32::NEG_INFINITY;
    loop {
        let (next, back) = py.detach(move || (receiver.recv_timeout(POLL), receiver));
        receiver = back;
        let mut latest = match next {
            Ok(fraction) => Some(fraction),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => break,
        };
        while let Ok(fraction) = receiver.try_recv() {
            latest = Some(fraction);
        }
        // Each fraction once: the callback sees them rise.
        let step = match (latest, &progress) {
            (Some(fraction), Some(callback)) if fraction > delivered => {
                delivered = fraction;
                callback.call1((fraction,)).map(drop)
            }
            _ => Ok(()),
        };
        if let Err(e) = step.and_then(|()| py.check_signals()) {
            cancel.store(true, Ordering::Relaxed);
            // A worker that stops in time is joined; one that does not finishes alone.
            let _ = py.detach(move || done.recv_timeout(GRACE));
            return Err(e);
        }
    }
    // The work has returned (the progress sender is dropped just before the outcome is
    // sent).
    let outcome = py
        .detach(move || done.recv())
        .unwrap_or_else(|_| Err("internal error in meshseg: the worker thread died".into()));
    match outcome {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(Failure::Cancelled)) => {
            Err(pyo3::exceptions::PyKeyboardInterrupt::new_err("cancelled"))
        }
        Ok(Err(failure)) => Err(convert::error(failure)),
        Err(panic) => Err(InternalError::new_err(panic)),
    }
}
