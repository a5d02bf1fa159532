//! The process-wide coalescer (`RxCoalescer::for_process`, as `rigsim node logger` runs it)
//! finds this process's connected TCP sockets, and takes a socket whose descriptor number once
//! belonged to a closed link as the new socket it is. A test binary of its own: the coalescer
//! manages every TCP socket of its process.
#![cfg(target_os = "linux")]

use rigsim_logger::rx_coalesce::{rcvbuf, RxCoalescer, RCVBUF_BYTES};
use std::net::{TcpListener, TcpStream};
use std::os::fd::IntoRawFd;
use std::time::Duration;

fn server_socket() -> (TcpListener, TcpStream, TcpStream) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let client = TcpStream::connect(listener.local_addr().unwrap()).unwrap();
    let (server, _) = listener.accept().unwrap();
    (listener, client, server)
}

fn shrink(fd: i32) {
    let small: libc::c_int = 4096;
    // SAFETY: setsockopt on a socket this test owns, with a valid c_int.
    unsafe {
        libc::setsockopt(
            fd,
            libc::SOL_SOCKET,
            libc::SO_RCVBUF,
            (&small as *const libc::c_int).cast(),
            4,
        );
    }
}

#[test]
fn finds_new_sockets_and_a_reused_descriptor_number() {
    let rmem_max: i32 = std::fs::read_to_string("/proc/sys/net/core/rmem_max")
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let want = RCVBUF_BYTES.min(2 * rmem_max);
    let (_l1, _c1, s1) = server_socket();
    let fd = s1.into_raw_fd();
    shrink(fd);
    assert!(rcvbuf(fd).unwrap() < want);
    let mut c = RxCoalescer::for_process();
    c.open_while(|| ());
    assert!(
        rcvbuf(fd).unwrap() >= want,
        "the scan did not take the socket: buffer {:?}",
        rcvbuf(fd)
    );

    // The link closes and another socket gets its descriptor number, with a small buffer.
    let (_l2, _c2, s2) = server_socket();
    let fd2 = s2.into_raw_fd();
    shrink(fd2);
    // SAFETY: dup2 onto `fd`, a descriptor this test owns (closing the old socket), then close
    // the new socket's first descriptor, so that `fd` is its only one.
    assert_eq!(unsafe { libc::dup2(fd2, fd) }, fd);
    assert_eq!(unsafe { libc::close(fd2) }, 0);
    assert!(rcvbuf(fd).unwrap() < want);
    // The next scan (once a second) sees a different socket behind the same number.
    std::thread::sleep(Duration::from_millis(1100));
    c.open_while(|| ());
    assert!(
        rcvbuf(fd).unwrap() >= want,
        "a reused descriptor number was not taken: buffer {:?}",
        rcvbuf(fd)
    );
    c.release(Duration::from_millis(10));
    // SAFETY: our own duplicate.
    unsafe { libc::close(fd) };
}
