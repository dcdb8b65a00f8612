//! A process-wide "stop what you are doing" flag, set by Ctrl-C in the REPL
//! and polled by long runs, which then stop and keep what they computed.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks the running computation to stop.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// True once a stop was requested (and not yet cleared).
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// Clears the flag before a new computation.
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}
