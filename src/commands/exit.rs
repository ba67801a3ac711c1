//! Exit codes: one contract for every command, so that a script or a Slurm array can tell
//! "refused, nothing done" from "failed while running" from "stopped, resumable".
//!
//! | code | meaning |
//! | --- | --- |
//! | 0 | complete |
//! | 1 | failed while running: a solver failure or a write error (disk full, lost lock); the reason is recorded |
//! | 2 | refused before anything was changed: bad scene or arguments, the file exists, the file is in use, no room to start |
//! | 130 / 143 | interrupted by SIGINT / SIGTERM (129: SIGHUP); the file says `interrupted` and `levee resume` continues it |

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// Every run (every member of a sweep) reached its end time.
pub const COMPLETE: u8 = 0;
/// A run failed while running (a solver failure, a write error); its file records why.
pub const FAILED: u8 = 1;
/// Refused before anything was changed (clap's own usage errors are 2 as well).
pub const REFUSED: u8 = 2;
/// Interrupted by SIGINT (128 + 2), resumable.
pub const SIGINT: u8 = 130;
/// Interrupted by SIGTERM (128 + 15), resumable.
pub const SIGTERM: u8 = 143;

/// The table `levee --help` ends with (README.md, "Exit codes", has the same).
pub const TABLE: &str = "\
Exit codes (the same for every command):
  0        complete
  1        failed while running: solver or I/O (disk full, lost lock); the file's status
           records the reason, `levee resume FILE` continues it
  2        refused before anything was changed: bad scene or arguments, file exists
           (no --force), file in use by another process, no room to start
  130/143  interrupted by SIGINT/SIGTERM (129: SIGHUP); status `interrupted`, resumable";

/// The exit code of a refusal.
pub fn refused() -> ExitCode {
    ExitCode::from(REFUSED)
}

/// The exit code of a failure while running.
pub fn failed() -> ExitCode {
    ExitCode::from(FAILED)
}

/// What SIGINT, SIGTERM and SIGHUP do to a command that runs: set [`Stop::flag`], which a run
/// polls to finish its step, write everything and mark itself `interrupted` instead of dying
/// with nothing saved; and record which signal came, for the exit code.
#[derive(Debug, Clone)]
pub struct Stop {
    /// Set by the first signal.
    pub flag: Arc<AtomicBool>,
    code: Arc<AtomicUsize>,
}

impl Stop {
    /// Install the handlers (once per process; the flag of a second call is never set).
    pub fn on_signals() -> Stop {
        let stop = Stop {
            flag: Arc::new(AtomicBool::new(false)),
            code: Arc::new(AtomicUsize::new(0)),
        };
        #[cfg(unix)]
        let signals = [
            (signal_hook::consts::SIGINT, SIGINT),
            (signal_hook::consts::SIGTERM, SIGTERM),
            (signal_hook::consts::SIGHUP, 129),
        ];
        #[cfg(not(unix))]
        let signals = [
            (signal_hook::consts::SIGINT, SIGINT),
            (signal_hook::consts::SIGTERM, SIGTERM),
        ];
        for (signal, code) in signals {
            // Without a handler the signal still stops the process, only not cleanly.
            let _ = signal_hook::flag::register_usize(signal, stop.code.clone(), code.into());
            let _ = signal_hook::flag::register(signal, stop.flag.clone());
        }
        // A file size limit (`ulimit -f`) would kill the process at the write that crosses it;
        // with a handler that write fails (EFBIG) and the run records the failure instead.
        #[cfg(unix)]
        let _ = signal_hook::flag::register(
            signal_hook::consts::SIGXFSZ,
            Arc::new(AtomicBool::new(false)),
        );
        stop
    }

    /// Whether a signal has come.
    pub fn requested(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }

    /// The exit code of a command its signal stopped: 128 + the signal (the last one, if
    /// several came; SIGINT's if none did, for a run that stopped for another request).
    pub fn exit_code(&self) -> ExitCode {
        match self.code.load(Ordering::Relaxed) {
            0 => ExitCode::from(SIGINT),
            c => ExitCode::from(u8::try_from(c).unwrap_or(SIGINT)),
        }
    }
}
