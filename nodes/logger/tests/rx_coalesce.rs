//! The kernel behaviour the logger's receive coalescing (`rigsim_logger::rx_coalesce`) relies
//! on, checked on a real loopback TCP connection with an edge-triggered epoll, the way zenoh's
//! tokio runtime waits for its sockets: under the high mark queued bytes do not wake the
//! reader; an opening does, at once; the reader gets every byte; a socket that reaches the mark
//! wakes the reader by itself; `release` hands everything over.
#![cfg(target_os = "linux")]

use rigsim_logger::rx_coalesce::{
    is_connected_tcp, rcvbuf, RxCoalescer, HIGH_MARK_BYTES, RCVBUF_BYTES,
};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::os::fd::AsRawFd;
use std::time::Duration;

/// An edge-triggered epoll on one socket, as tokio registers it.
struct EdgeEpoll(i32);

impl EdgeEpoll {
    fn on(fd: i32) -> Self {
        // SAFETY: plain epoll syscalls on descriptors this test owns.
        let ep = unsafe { libc::epoll_create1(0) };
        assert!(ep >= 0);
        let mut ev = libc::epoll_event {
            events: (libc::EPOLLIN | libc::EPOLLET) as u32,
            u64: 7,
        };
        assert_eq!(
            unsafe { libc::epoll_ctl(ep, libc::EPOLL_CTL_ADD, fd, &mut ev) },
            0
        );
        EdgeEpoll(ep)
    }

    /// Whether the socket was reported readable within `ms` milliseconds.
    fn woke_within(&self, ms: i32) -> bool {
        let mut evs = [libc::epoll_event { events: 0, u64: 0 }; 4];
        // SAFETY: evs is writable for 4 events.
        let n = unsafe { libc::epoll_wait(self.0, evs.as_mut_ptr(), 4, ms) };
        assert!(n >= 0);
        n > 0
    }
}

impl Drop for EdgeEpoll {
    fn drop(&mut self) {
        // SAFETY: our own epoll descriptor.
        unsafe { libc::close(self.0) };
    }
}

fn connected_pair() -> (TcpListener, TcpStream, TcpStream) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let client = TcpStream::connect(listener.local_addr().unwrap()).unwrap();
    let (server, _) = listener.accept().unwrap();
    server.set_nonblocking(true).unwrap();
    (listener, client, server)
}

/// Reads what is queued now (non-blocking), as zenoh's reader does after a wake-up.
fn read_queued(s: &mut TcpStream) -> usize {
    let mut buf = vec![0u8; 1 << 20];
    let mut total = 0;
    loop {
        match s.read(&mut buf) {
            Ok(0) => return total,
            Ok(n) => total += n,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => return total,
            Err(e) => panic!("{e}"),
        }
    }
}

#[test]
fn only_connected_tcp_sockets_are_taken() {
    let (listener, client, server) = connected_pair();
    assert!(is_connected_tcp(client.as_raw_fd()));
    assert!(is_connected_tcp(server.as_raw_fd()));
    assert!(
        !is_connected_tcp(listener.as_raw_fd()),
        "a listener has no peer"
    );
    let udp = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    assert!(!is_connected_tcp(udp.as_raw_fd()));
    let file = std::fs::File::open("/proc/self/status").unwrap();
    assert!(!is_connected_tcp(file.as_raw_fd()));
}

#[test]
fn queued_bytes_wake_the_reader_only_when_opened_and_none_is_lost() {
    let (_l, mut client, mut server) = connected_pair();
    let mut c = RxCoalescer::for_sockets(&[server.as_raw_fd()]);
    // The buffer is far larger than what is held back, so the sender's window stays open. The
    // kernel gives twice what is asked, at most twice net.core.rmem_max.
    let rmem_max: i32 = std::fs::read_to_string("/proc/sys/net/core/rmem_max")
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let want = RCVBUF_BYTES.min(2 * rmem_max);
    let got = rcvbuf(server.as_raw_fd()).unwrap();
    assert!(
        got >= want,
        "receive buffer {got} bytes, expected at least {want}"
    );
    let ep = EdgeEpoll::on(server.as_raw_fd());
    // 300-byte "batches", as a publisher sends them, well under the mark.
    for _ in 0..10 {
        client.write_all(&[0xA5; 300]).unwrap();
    }
    assert!(
        !ep.woke_within(100),
        "3 000 bytes under a {HIGH_MARK_BYTES}-byte mark woke the reader"
    );
    // The opening wakes the reader while the caller's work runs, and the reader gets it all.
    let woke = c.open_while(|| ep.woke_within(1000));
    assert!(woke, "lowering the mark did not wake the reader");
    assert_eq!(read_queued(&mut server), 3000);
    // Closed again: new bytes wait.
    client.write_all(&[0x5A; 300]).unwrap();
    assert!(!ep.woke_within(100));
    // Enough queued bytes wake the reader without an opening (the bound on any delay).
    client
        .write_all(&vec![1u8; HIGH_MARK_BYTES as usize])
        .unwrap();
    assert!(
        ep.woke_within(1000),
        "a full mark's worth of bytes did not wake the reader"
    );
    assert_eq!(read_queued(&mut server), 300 + HIGH_MARK_BYTES as usize);
}

#[test]
fn release_lets_everything_through_and_says_whether_it_was_read() {
    let (_l, mut client, mut server) = connected_pair();
    let mut c = RxCoalescer::for_sockets(&[server.as_raw_fd()]);
    let ep = EdgeEpoll::on(server.as_raw_fd());
    client.write_all(&[3u8; 500]).unwrap();
    assert!(!ep.woke_within(100));
    // Nobody reads: release reports it after its wait.
    assert!(!c.release(Duration::from_millis(30)));
    assert!(
        ep.woke_within(1000),
        "after release the socket is at the kernel's default mark"
    );
    // A reader that drains the socket: release reports success.
    let mut c = RxCoalescer::for_sockets(&[server.as_raw_fd()]);
    client.write_all(&[4u8; 500]).unwrap();
    let reader = std::thread::spawn(move || {
        let mut got = 0;
        let ep = EdgeEpoll::on(server.as_raw_fd());
        while got < 1000 {
            if ep.woke_within(2000) || got > 0 {
                got += read_queued(&mut server);
            }
        }
        got
    });
    assert!(
        c.release(Duration::from_secs(5)),
        "the socket was not read empty"
    );
    assert_eq!(reader.join().unwrap(), 1000);
}

/// A reader thread parked in an edge-triggered `epoll_wait` (zenoh's receive thread) that reads
/// what is queued each time it is woken; returns the total it has read so far.
fn spawn_reader(
    server: TcpStream,
) -> (
    std::sync::Arc<std::sync::atomic::AtomicUsize>,
    std::sync::Arc<std::sync::atomic::AtomicBool>,
) {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let total = std::sync::Arc::new(AtomicUsize::new(0));
    let stop = std::sync::Arc::new(AtomicBool::new(false));
    let (t, s) = (total.clone(), stop.clone());
    std::thread::spawn(move || {
        let mut server = server;
        let ep = EdgeEpoll::on(server.as_raw_fd());
        while !s.load(Ordering::Relaxed) {
            if ep.woke_within(50) {
                t.fetch_add(read_queued(&mut server), Ordering::Relaxed);
            }
        }
    });
    (total, stop)
}

/// The logger opens its sockets with almost no work to do when its queues are empty, so the mark
/// can be raised again before the woken reader collects its event; epoll then checks the socket
/// anew, finds it below the mark and drops the event. Each opening must still hand the bytes
/// over: else a link that carries only keep-alives is never read and expires (10 s lease) —
/// what the logger's health test saw in CI.
#[test]
fn every_opening_wakes_a_reader_that_collects_its_event_late() {
    use std::sync::atomic::Ordering;
    let (_l, mut client, server) = connected_pair();
    let mut c = RxCoalescer::for_sockets(&[server.as_raw_fd()]);
    let (total, stop) = spawn_reader(server);
    for round in 1..=20usize {
        // A keep-alive-sized message, far under the mark: it waits for the opening.
        client.write_all(&[0xA5; 4]).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        assert_eq!(
            total.load(Ordering::Relaxed),
            4 * (round - 1),
            "round {round}: bytes under the mark woke the reader"
        );
        // An opening with nothing else to do, as the logger's drain of empty queues.
        c.open_while(|| ());
        // The opening is over (the mark is back up): what it let through is read without
        // another opening. 1 s of slack for a loaded machine; no timing is asserted.
        let until = std::time::Instant::now() + Duration::from_secs(1);
        while total.load(Ordering::Relaxed) < 4 * round && std::time::Instant::now() < until {
            std::thread::sleep(Duration::from_millis(1));
        }
        assert_eq!(
            total.load(Ordering::Relaxed),
            4 * round,
            "round {round}: the opening did not hand the queued bytes to the reader"
        );
    }
    stop.store(true, Ordering::Relaxed);
}
