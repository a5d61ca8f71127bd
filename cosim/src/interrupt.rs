//! SIGINT / SIGTERM during `cosim run`: the stepping loops notice a flag,
//! stop, and leave their sidecars at `"complete": false` with the reason,
//! so the user sees which cases to rerun and a rerun redoes them. SIGTERM
//! is what Slurm (preemption, time limit) and Kubernetes send first.
//!
//! The handler is installed with `SA_RESETHAND`: a second Ctrl-C kills the
//! process at once (the sidecars still say incomplete, as after SIGKILL).

use std::sync::atomic::{AtomicI32, Ordering};

/// The first signal received, 0 if none.
static SIGNAL: AtomicI32 = AtomicI32::new(0);

#[cfg(unix)]
extern "C" fn on_signal(sig: libc::c_int) {
    // An atomic store is async-signal-safe.
    let _ = SIGNAL.compare_exchange(0, sig, Ordering::Relaxed, Ordering::Relaxed);
}

/// Installs the handler for SIGINT and SIGTERM (no-op off Unix).
pub fn install() {
    #[cfg(unix)]
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: a zeroed sigaction with a handler that only stores an atomic.
        unsafe {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            sa.sa_flags = libc::SA_RESETHAND | libc::SA_RESTART;
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
    }
}

/// The name of the signal that interrupted the run, if one did.
pub fn received() -> Option<&'static str> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        #[cfg(unix)]
        libc::SIGINT => Some("SIGINT"),
        #[cfg(unix)]
        libc::SIGTERM => Some("SIGTERM"),
        _ => Some("a signal"),
    }
}
