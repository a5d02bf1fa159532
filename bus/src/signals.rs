//! SIGINT/SIGTERM: the first asks for a clean shutdown; only a third, or one after
//! [`SHUTDOWN_GRACE`], exits at once.
//!
//! Why not "second signal exits": Ctrl-C in a terminal sends SIGINT to the whole process group,
//! and `rigsim launch` / `rigsim demo`, woken by the same SIGINT, then send SIGTERM to every node.
//! Every node therefore gets two signals a few milliseconds apart for one Ctrl-C. When the second
//! one exited at once, the FFB node's zero-torque write raced its own exit and the logger's MCAP
//! lost its summary. A second signal within the grace period is the launcher repeating the
//! request, not the user insisting; a third (Ctrl-C pressed again), or any signal once the grace
//! period is over (clean-up stuck), is the user insisting and ends the process with status 130.

use anyhow::{Context, Result};
use std::sync::atomic::{AtomicBool, AtomicI64, AtomicU32, Ordering};
use std::sync::{Arc, Once};
use std::time::Duration;

/// After the first signal, how long further signals (up to the third) are taken as the same
/// shutdown request instead of an order to exit at once. Long enough for the launcher's SIGTERM
/// that follows a terminal's SIGINT (milliseconds), short enough that a user who presses Ctrl-C
/// again after a few seconds of a stuck clean-up gets out.
pub const SHUTDOWN_GRACE: Duration = Duration::from_secs(3);

/// Exit status of a forced exit (128 + SIGINT, as a shell reports an interrupted program).
const FORCED_EXIT_STATUS: i32 = 130;

/// Signals received by this process (SIGINT and SIGTERM together).
static RECEIVED: AtomicU32 = AtomicU32::new(0);
/// CLOCK_MONOTONIC of the first signal [ns].
static FIRST_NS: AtomicI64 = AtomicI64::new(0);

/// What to do on the `n`-th signal (1-based) that arrives `since_first` after the first one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum OnSignal {
    /// Ask every node of the process to shut down cleanly.
    Shutdown,
    /// Already shutting down: let the clean-up finish.
    KeepCleaningUp,
    /// Exit now, clean-up or not.
    ExitNow,
}

pub(crate) fn on_signal(n: u32, since_first: Duration) -> OnSignal {
    match n {
        0 | 1 => OnSignal::Shutdown,
        2 if since_first <= SHUTDOWN_GRACE => OnSignal::KeepCleaningUp,
        _ => OnSignal::ExitNow,
    }
}

/// Installs the process-wide policy once, and makes SIGINT/SIGTERM set `flag` (a node's own
/// shutdown flag; several nodes in one process each get theirs).
pub(crate) fn install(flag: Arc<AtomicBool>) -> Result<()> {
    static POLICY: Once = Once::new();
    let mut installed: Result<()> = Ok(());
    POLICY.call_once(|| installed = install_policy());
    installed?;
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, flag.clone()).context("installing signal handlers")?;
    }
    Ok(())
}

fn install_policy() -> Result<()> {
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // SAFETY: the action only uses atomics, clock_gettime(2), write(2) and _exit(2), all
        // async-signal-safe; it allocates nothing and takes no lock.
        unsafe {
            signal_hook::low_level::register(sig, || {
                let now = crate::clock::mono_now_ns();
                let n = RECEIVED.fetch_add(1, Ordering::SeqCst) + 1;
                if n == 1 {
                    FIRST_NS.store(now, Ordering::SeqCst);
                }
                // 0 while another thread's handler has not stored the first time yet.
                let first = FIRST_NS.load(Ordering::SeqCst);
                let since = Duration::from_nanos(if first == 0 {
                    0
                } else {
                    (now - first).max(0) as u64
                });
                match on_signal(n, since) {
                    OnSignal::Shutdown => {}
                    OnSignal::KeepCleaningUp => say(
                        b"rigsim: shutting down, finishing clean-up (a third Ctrl-C exits at once)\n",
                    ),
                    OnSignal::ExitNow => {
                        say(b"rigsim: exiting at once, clean-up skipped\n");
                        libc::_exit(FORCED_EXIT_STATUS);
                    }
                }
            })
        }
        .context("installing signal handlers")?;
    }
    Ok(())
}

/// Writes to stderr from a signal handler (write(2); no allocation, no lock).
fn say(msg: &[u8]) {
    // SAFETY: a valid buffer of `msg.len()` bytes; a short or failed write is harmless here.
    unsafe { libc::write(2, msg.as_ptr().cast(), msg.len()) };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_signal_within_the_grace_period_keeps_the_clean_up_going() {
        let ms = Duration::from_millis;
        assert_eq!(on_signal(1, ms(0)), OnSignal::Shutdown);
        // The launcher's SIGTERM right after the terminal's SIGINT.
        assert_eq!(on_signal(2, ms(5)), OnSignal::KeepCleaningUp);
        assert_eq!(on_signal(2, SHUTDOWN_GRACE), OnSignal::KeepCleaningUp);
        // Ctrl-C pressed again, or clean-up stuck past the grace period.
        assert_eq!(on_signal(3, ms(10)), OnSignal::ExitNow);
        assert_eq!(on_signal(2, SHUTDOWN_GRACE + ms(1)), OnSignal::ExitNow);
    }
}
