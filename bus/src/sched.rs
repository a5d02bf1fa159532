//! Best-effort real-time scheduling for the rig's 1 kHz loop threads, physics and FFB (Linux):
//! SCHED_FIFO and CPU pinning. Refusal is normal on a desktop without `CAP_SYS_NICE` / rtprio
//! limits; the node logs it and runs at normal priority. Set it after the node's bus is up:
//! threads started later inherit it, and zenoh's must not.

/// Asks for SCHED_FIFO at `priority` (1..99) for the calling thread. Err: why not.
pub fn set_realtime_priority(priority: i32) -> Result<(), String> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pid 0 = the calling thread; `param` is a valid sched_param.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(format!(
            "SCHED_FIFO {priority} refused: {}",
            std::io::Error::last_os_error()
        ))
    }
}

/// Pins the calling thread to the last CPU it may run on (away from CPU 0, where most
/// interrupts land). Err: why not (one CPU only, or refused).
pub fn pin_to_last_cpu() -> Result<usize, String> {
    // SAFETY: cpu_set_t is plain data; sched_getaffinity/setaffinity with pid 0 act on this thread.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return Err(format!(
                "sched_getaffinity: {}",
                std::io::Error::last_os_error()
            ));
        }
        let allowed: Vec<usize> = (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect();
        let Some(&cpu) = allowed.last() else {
            return Err("no CPU in the affinity mask".into());
        };
        if allowed.len() < 2 {
            return Err(format!("only CPU {cpu} available; not pinning"));
        }
        let mut one: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(cpu, &mut one);
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &one) != 0 {
            return Err(format!(
                "pinning to CPU {cpu}: {}",
                std::io::Error::last_os_error()
            ));
        }
        Ok(cpu)
    }
}
