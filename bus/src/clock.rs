/// CLOCK_MONOTONIC [ns]. Shared by all processes on one PC, so a receiver can subtract a
/// sender's `Header::sent_mono_ns` from its own receive time to get the one-hop latency.
pub fn mono_now_ns() -> i64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec * 1_000_000_000 + ts.tv_nsec
}
