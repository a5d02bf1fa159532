//! Fewer, larger reads of the bus: the logger's TCP sockets wake its receive thread a few times
//! per poll period instead of once per incoming batch.
//!
//! Why: every rigsim publisher sends about one zenoh batch per millisecond (the data plane's
//! latency needs it), and each batch arriving at an idle logger wakes the logger's zenoh receive
//! thread. On a VM a wake-up costs tens of µs before any work, and with several publishers it
//! was most of the logger's CPU (`rigsim bench logger`, part 5). The logger alone does not need
//! its data within a millisecond: it writes chunks every 500 ms.
//!
//! How: Linux's `SO_RCVLOWAT` on a TCP socket keeps `epoll` from reporting it readable until that
//! many bytes are queued. [`RxCoalescer`] sets a high mark on each connected TCP socket of this
//! process (all of them zenoh links: the logger opens no other), and once per drain period
//! opens them: it lowers the mark to 1 byte, which makes the kernel signal the queued data at
//! once (`tcp_set_rcvlowat` calls `tcp_data_ready`), and raises it again once the logger's main
//! loop has drained its queue and zenoh has begun reading every socket that held bytes (the
//! mark must stay low until then: epoll checks the mark again when the reader collects the
//! event, see [`RxCoalescer::open_while`]). zenoh reads the
//! bytes that are there on each wake-up whatever the mark (a non-blocking `recv` returns what is
//! queued), so nothing is held back but the wake-up.
//!
//! Bounds, whatever happens to this thread:
//! - a socket with [`HIGH_MARK_BYTES`] queued wakes zenoh by itself, so a stalled or dead
//!   coalescer delays data by at most that much traffic, never loses it;
//! - each managed socket gets a receive buffer of at least [`RCVBUF_BYTES`] (8× the mark, in the
//!   kernel's accounting, which counts buffer overhead too; 3.25× where `net.core.rmem_max` is
//!   Linux's default 212 992), so the bytes held back never close the sender's TCP window and
//!   never hold up a publisher's transmit queue: without it the kernel sized the buffer from the
//!   mark alone, and `nstat` counted a near-zero window (`TCPWantZeroWindowAdv`) in a 10 s run
//!   of `rigsim bench logger`;
//! - a closed or reset link is signalled regardless of the mark (`RCV_SHUTDOWN`).
//!
//! Cost: a message's `log_time` (receive time) is when zenoh read it, up to one drain period
//! after it reached the socket, so `log_time − publish_time` is no longer the bus latency alone.
//! `rigsim node logger --no-coalesce` turns it off.

use std::os::fd::RawFd;
use std::time::{Duration, Instant};

/// The mark a socket has between openings [bytes]: about 160 ms of the rig's traffic from one
/// publisher (~0.8 MB/s), more than one [`crate::node::DRAIN_PERIOD`], and well under the
/// receive buffer each socket is given ([`RCVBUF_BYTES`]).
pub const HIGH_MARK_BYTES: i32 = 128 * 1024;

/// Receive buffer each managed socket gets at least [bytes, as `getsockopt(SO_RCVBUF)` reports
/// it: the kernel doubles the value asked for, and caps it at `net.core.rmem_max` × 2].
pub const RCVBUF_BYTES: i32 = 8 * HIGH_MARK_BYTES;

/// Longest an opening waits for zenoh to start reading the sockets that hold bytes [s]. zenoh's
/// receive thread reacts within well under a millisecond when it is not held up; a reader
/// stalled longer (a paused VM) gets the bytes at a later opening. 100 openings a lease (10 s)
/// each this long: a link expires only if its reader cannot run for 20 ms at every one of them.
pub const OPENING_MAX: Duration = Duration::from_millis(20);

/// How often an opening looks whether the reading has begun [s]: the logger's thread sleeps in
/// between, which leaves the CPU to zenoh's receive thread on a 2-core PC.
const OPENING_POLL: Duration = Duration::from_micros(200);

/// Sets and toggles `SO_RCVLOWAT` on TCP sockets.
pub struct RxCoalescer {
    fds: Vec<RawFd>,
    /// The inode of each of `fds` when it was taken (tells a reused descriptor number apart).
    inodes: Vec<Option<u64>>,
    /// `Some(time of the last scan)`: manages every connected TCP socket of the process, found
    /// again once a second. `None`: manages the sockets it was given, nothing else.
    last_scan: Option<Option<Instant>>,
}

impl RxCoalescer {
    /// Manages every connected TCP socket of this process: for a process whose only TCP
    /// sockets are its zenoh links (`rigsim node logger`).
    pub fn for_process() -> Self {
        Self {
            fds: Vec::new(),
            inodes: Vec::new(),
            last_scan: Some(None),
        }
    }

    /// Manages exactly `fds` (connected TCP sockets the caller owns), and gives them the mark.
    pub fn for_sockets(fds: &[RawFd]) -> Self {
        for &fd in fds {
            take(fd);
        }
        Self {
            fds: fds.to_vec(),
            inodes: fds.iter().map(|&fd| inode(fd)).collect(),
            last_scan: None,
        }
    }

    /// Lets queued bytes through while `work` runs: lowers the mark (the kernel wakes zenoh's
    /// receive thread for every socket with bytes queued), runs `work`, then waits until zenoh
    /// has begun reading every socket that held bytes (at most [`OPENING_MAX`]), and raises the
    /// mark again. Re-scans the process's sockets once a second (new peers connect, links close).
    ///
    /// Why the wait: lowering the mark only queues a readiness event; epoll checks the socket
    /// again when the reader collects it, and with the mark already back up it finds the socket
    /// "not readable" and drops the event (edge-triggered, so nothing repeats it). Raising the
    /// mark as soon as `work` returned lost most openings on this VM (the reader thread is
    /// woken but runs after a few tens of µs): a link carrying only zenoh's keep-alives was then
    /// not read for 10 s and expired, and the logger lost its session
    /// (`tests/rx_coalesce.rs::every_opening_wakes_a_reader_that_collects_its_event_late`).
    /// A socket zenoh has still not read when the wait ends keeps its bytes for the next
    /// opening (or until [`HIGH_MARK_BYTES`] have queued): later, never lost.
    pub fn open_while<R>(&mut self, work: impl FnOnce() -> R) -> R {
        if let Some(last) = self.last_scan {
            if last.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
                self.rescan();
            }
        }
        let held: Vec<i32> = self.fds.iter().map(|&fd| queued_bytes(fd)).collect();
        for &fd in &self.fds {
            set_rcvlowat(fd, 1);
        }
        let r = work();
        let until = Instant::now() + OPENING_MAX;
        while !self.reading_began(&held) && Instant::now() < until {
            std::thread::sleep(OPENING_POLL);
        }
        for &fd in &self.fds {
            set_rcvlowat(fd, HIGH_MARK_BYTES);
        }
        r
    }

    /// Whether every socket that held bytes when the opening began has been read since: it holds
    /// fewer bytes now (zenoh, once woken, reads a socket until it is empty).
    fn reading_began(&self, held: &[i32]) -> bool {
        self.fds
            .iter()
            .zip(held)
            .all(|(&fd, &h)| h == 0 || queued_bytes(fd) < h)
    }

    /// Finds the connected TCP sockets of this process and gives new ones the high mark.
    fn rescan(&mut self) {
        self.last_scan = Some(Some(Instant::now()));
        let mut now = Vec::new();
        if let Ok(dir) = std::fs::read_dir("/proc/self/fd") {
            for e in dir.flatten() {
                if let Some(fd) = e.file_name().to_str().and_then(|s| s.parse::<RawFd>().ok()) {
                    if is_connected_tcp(fd) {
                        now.push(fd);
                    }
                }
            }
        }
        // A socket is new if its descriptor is, or if a closed link's descriptor number now
        // belongs to another socket (a different inode): both get their buffer and mark.
        let seen: Vec<(RawFd, Option<u64>)> = self
            .fds
            .iter()
            .copied()
            .zip(self.inodes.iter().copied())
            .collect();
        let mut inodes = Vec::with_capacity(now.len());
        for &fd in &now {
            let ino = inode(fd);
            if !seen.contains(&(fd, ino)) {
                take(fd);
            }
            inodes.push(ino);
        }
        self.fds = now;
        self.inodes = inodes;
    }

    /// Back to the kernel's default mark (1 byte) on every managed socket, then waits (at most
    /// `wait_max`) until zenoh has read what they held, so what reached this PC before a
    /// shutdown is handed to the subscribers before the caller's last drain. Returns whether
    /// every socket was read empty in time.
    pub fn release(&mut self, wait_max: Duration) -> bool {
        for &fd in &self.fds {
            set_rcvlowat(fd, 1);
        }
        let until = Instant::now() + wait_max;
        let mut empty = false;
        while !empty && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(1));
            empty = self.fds.iter().all(|&fd| queued_bytes(fd) == 0);
        }
        // The last batch read is still being routed to the subscribers (microseconds).
        std::thread::sleep(Duration::from_millis(2));
        self.fds.clear();
        self.inodes.clear();
        empty
    }
}

impl Drop for RxCoalescer {
    fn drop(&mut self) {
        for &fd in &self.fds {
            set_rcvlowat(fd, 1);
        }
    }
}

fn getsockopt_int(fd: RawFd, level: i32, name: i32) -> Option<i32> {
    let mut v: libc::c_int = 0;
    let mut len = std::mem::size_of::<libc::c_int>() as libc::socklen_t;
    // SAFETY: v and len are valid for writes of the sizes given; an fd that is not a socket
    // gives ENOTSOCK, not undefined behaviour.
    let r = unsafe {
        libc::getsockopt(
            fd,
            level,
            name,
            (&mut v as *mut libc::c_int).cast(),
            &mut len,
        )
    };
    (r == 0).then_some(v)
}

/// Not Linux: no socket is found, so the coalescer does nothing (the `SO_RCVLOWAT` behaviour
/// it relies on is Linux's).
#[cfg(not(target_os = "linux"))]
pub fn is_connected_tcp(_fd: RawFd) -> bool {
    false
}

/// A connected TCP socket (IPv4 or IPv6): not a listener, a UDP socket, a pipe or a file.
#[cfg(target_os = "linux")]
pub fn is_connected_tcp(fd: RawFd) -> bool {
    let stream = getsockopt_int(fd, libc::SOL_SOCKET, libc::SO_TYPE) == Some(libc::SOCK_STREAM);
    let inet = matches!(
        getsockopt_int(fd, libc::SOL_SOCKET, libc::SO_DOMAIN),
        Some(libc::AF_INET) | Some(libc::AF_INET6)
    );
    if !(stream && inet) {
        return false;
    }
    let mut addr: libc::sockaddr_storage = unsafe { std::mem::zeroed() };
    let mut len = std::mem::size_of::<libc::sockaddr_storage>() as libc::socklen_t;
    // SAFETY: addr and len describe a writable sockaddr_storage.
    unsafe {
        libc::getpeername(
            fd,
            (&mut addr as *mut libc::sockaddr_storage).cast(),
            &mut len,
        ) == 0
    }
}

/// A socket's first mark, after making sure its receive buffer is at least [`RCVBUF_BYTES`]
/// (never shrinking one the kernel has already grown).
fn take(fd: RawFd) {
    if rcvbuf(fd).is_some_and(|b| b < RCVBUF_BYTES) {
        setsockopt_int(fd, libc::SO_RCVBUF, RCVBUF_BYTES / 2);
    }
    set_rcvlowat(fd, HIGH_MARK_BYTES);
}

/// The inode behind a descriptor (`fstat`), `None` for a closed one.
fn inode(fd: RawFd) -> Option<u64> {
    let mut st: libc::stat = unsafe { std::mem::zeroed() };
    // SAFETY: st is a writable stat buffer.
    (unsafe { libc::fstat(fd, &mut st) } == 0).then_some(st.st_ino as u64)
}

/// A socket's receive buffer as the kernel reports it [bytes].
pub fn rcvbuf(fd: RawFd) -> Option<i32> {
    getsockopt_int(fd, libc::SOL_SOCKET, libc::SO_RCVBUF)
}

fn set_rcvlowat(fd: RawFd, bytes: i32) {
    setsockopt_int(fd, libc::SO_RCVLOWAT, bytes);
}

/// Sets a `SOL_SOCKET` option. A stale fd gives an error, which is ignored: the next rescan
/// drops it.
fn setsockopt_int(fd: RawFd, name: i32, value: i32) {
    let v: libc::c_int = value;
    // SAFETY: v is a valid c_int for the duration of the call.
    unsafe {
        libc::setsockopt(
            fd,
            libc::SOL_SOCKET,
            name,
            (&v as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        );
    }
}

/// Bytes queued for reading on a socket (`FIONREAD`); 0 for an fd that is no longer a socket.
fn queued_bytes(fd: RawFd) -> i32 {
    let mut n: libc::c_int = 0;
    // SAFETY: FIONREAD writes one c_int.
    let r = unsafe { libc::ioctl(fd, libc::FIONREAD, &mut n) };
    if r == 0 {
        n
    } else {
        0
    }
}
