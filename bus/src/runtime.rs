//! How many threads zenoh itself runs in a process.

/// zenoh's runtime configuration variable; zenoh reads it once, when its first runtime starts.
const ZENOH_RUNTIME: &str = "ZENOH_RUNTIME";

/// All of zenoh's receive-side runtimes (`rx`, `acc`, `app`) handed over to its single `net`
/// thread, so a received message is read, routed and given to the subscriber callback on one
/// thread instead of being passed between three (each pass a futex wake and, on a VM, an
/// expensive context switch).
pub const ONE_RECEIVE_THREAD: &str =
    "(rx: (handover: net), acc: (handover: net), app: (handover: net))";

/// Runs zenoh's receive path on one thread ([`ONE_RECEIVE_THREAD`]); every rigsim binary calls it.
/// A rigsim process's zenoh callbacks only copy a payload into a queue or a slot, so one thread
/// is plenty, and each hand-off it saves is a wake-up of another thread. Measured on this 2-core
/// VM (load 2-3): one bus hop p50 ratio to raw UDP 4.5-6.3 with zenoh's default runtimes, 1.5-3.4
/// with this (`rigsim bench bus`, 4 interleaved runs); the logger process at the rig's load
/// (4 101 messages/s) 14.6 % of a core before, 8.3 % after (`rigsim bench logger`).
/// zenoh's transmit runtime is left as it is: a publisher never waits for a receive.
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
