//! How many threads zenoh itself runs in a process.

/// zenoh's runtime configuration variable; zenoh reads it once, when its first runtime starts.
const ZENOH_RUNTIME: &str = "ZENOH_RUNTIME";

/// All of zenoh's receive-side runtimes (`rx`, `acc`, `app`) handed over to its single `net`
/// thread, so a received message is read, routed and given to the subscriber callback on one
/// thread instead of being passed between three (each pass a futex wake and, on a VM, an
/// expensive context switch).
pub const ONE_RECEIVE_THREAD: &str = "(rx: (handover: net), acc: (handover: net), app: (handover: net))";

/// Runs zenoh's receive path on one thread ([`ONE_RECEIVE_THREAD`]) — for a process that only
/// records what it receives and does not care about a few hundred microseconds of latency (the
/// logger). At the rig's load (4 101 messages/s) the logger process used 14.6 % of a core with
/// zenoh's default runtimes and 8.3 % with this (`rigsim bench logger`, this 2-core VM).
///
/// A value the user has already set is kept. Call it first thing in `main`, before any other
/// thread exists (it sets an environment variable) and before the first zenoh session opens
/// (zenoh reads the variable once). Returns the value in effect.
pub fn zenoh_receive_on_one_thread() -> String {
    match std::env::var(ZENOH_RUNTIME) {
        Ok(v) => v,
        Err(_) => {
            std::env::set_var(ZENOH_RUNTIME, ONE_RECEIVE_THREAD);
            ONE_RECEIVE_THREAD.to_string()
        }
    }
}
