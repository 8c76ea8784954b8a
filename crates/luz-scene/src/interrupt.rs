//! The process's stop request: set from a signal handler (SIGINT, SIGTERM),
//! read by the parser between tokens and by the renderers between rays, so a
//! long parse or a tile that never ends stops within a moment of the signal.
//!
//! One flag for the process, because a signal is one for the process. Tests
//! that render in-process never set it; they stop renders through their own
//! cancel flags.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);
static BY_TIME_LIMIT: AtomicBool = AtomicBool::new(false);

/// Ask every parse and render in the process to stop. Async-signal-safe: one
/// atomic store. Returns whether a stop had been asked for already.
#[inline]
pub fn request() -> bool {
    REQUESTED.swap(true, Ordering::SeqCst)
}

/// Whether a stop has been asked for.
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// The flag itself, for code that takes a cancel flag.
pub fn flag() -> &'static AtomicBool {
    &REQUESTED
}

/// Ask for a stop because the run's time limit (`--max-time`) is reached.
pub fn request_for_time_limit() {
    BY_TIME_LIMIT.store(true, Ordering::SeqCst);
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether the stop asked for is the time limit's (not a signal's).
pub fn by_time_limit() -> bool {
    BY_TIME_LIMIT.load(Ordering::Relaxed)
}

/// How a stop is described in messages: "interrupted", or the time limit.
pub fn what_stopped() -> &'static str {
    if by_time_limit() {
        "stopped at the --max-time limit"
    } else {
        "interrupted"
    }
}
