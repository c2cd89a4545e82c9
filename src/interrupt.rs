//! Interruption by SIGINT (Ctrl-C) or SIGTERM: the long commands (`mta simulate`,
//! `mta sweep`, `mta reproduce`) install a handler that only raises a flag; their runs check
//! it at every output sample and stop there, so that every row is written whole, the summary
//! is written (atomically) and marked interrupted, and the tool exits with
//! [`EXIT_STATUS`]. A second signal exits at once with the same status (files written
//! atomically or row by row stay readable even then).
//!
//! The flag is process-wide, like the signals; until [`install`] is called (never in a
//! library user's process unless it asks) [`requested`] is always `false`.

use std::sync::atomic::{AtomicBool, Ordering};

/// Exit status after an interruption: 128 + SIGINT, the shell's convention.
pub const EXIT_STATUS: u8 = 130;

static REQUESTED: AtomicBool = AtomicBool::new(false);
static INSTALLED: AtomicBool = AtomicBool::new(false);

/// Installs the SIGINT/SIGTERM handler (once; later calls do nothing).
pub fn install() -> Result<(), ctrlc::Error> {
    if INSTALLED.swap(true, Ordering::SeqCst) {
        return Ok(());
    }
    ctrlc::set_handler(|| {
        if REQUESTED.swap(true, Ordering::SeqCst) {
            // The second signal: the user does not want to wait for the current sample.
            std::process::exit(i32::from(EXIT_STATUS));
        }
    })
}

/// Whether an interruption was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}
