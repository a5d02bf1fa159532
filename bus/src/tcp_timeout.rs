//! A bound on how long a room router's TCP connections to other PCs hold unacknowledged data
//! (`TCP_USER_TIMEOUT`), which zenoh 1.10.2 neither sets nor exposes.
//!
//! Why (tests/room_netns.rs, `a_room_link_down_for_longer_than_the_lease_comes_back`): when a
//! room PC's network link goes down, the routers still sending to it (the cockpit, 1 kHz of
//! vehicle states for the engineering logger) fill the kernel's send buffer. On the lease (10 s)
//! zenoh closes the transport, and its TLS link's close first flushes the TLS stream
//! (`zenoh-link-tls` `LinkUnicastTls::close`), with no timeout: with the buffer full that flush
//! waits until the kernel gives the connection up, by default after 15 retransmissions
//! (`net.ipv4.tcp_retries2`), about 15 minutes, or until the link comes back. Until then the
//! transport is half closed: its routing face stays, with the lost host's subscriptions and
//! liveliness tokens, which the other routers keep seeing through this one (the remote
//! engineer still saw the engineering logger 12 s after its link went down: 9 of 9 runs of the
//! test), and the reconnecting host meets the stale face. The routers that closed such a socket
//! with unsent data in it stood still for 10 s besides: zenoh sets `SO_LINGER` to 10 s, so
//! close(2) blocks, here on the router's one receive thread ([`crate::ONE_RECEIVE_THREAD`]), and
//! the router's other leases expired meanwhile, its own logger's loopback link included. With
//! the timeout the kernel fails the dead connection before the lease: the socket's close neither
//! flushes nor lingers, and the test passed in 30 of 31 runs (the last 12 all; the one failure,
//! the logger not seen again from the remote within 30 s, is not explained).

use std::time::Duration;

/// How long data sent to another PC may stay unacknowledged before the kernel fails the
/// connection: below zenoh's 10 s lease, so a transport zenoh closes on the lease never waits on
/// its socket.
pub const ROOM_TCP_USER_TIMEOUT: Duration = Duration::from_secs(8);

/// How often the process's sockets are looked at: zenoh opens a new connection on each
/// reconnection (and accepted ones), each one bounded at most this long after it opens.
const SCAN_EVERY: Duration = Duration::from_millis(250);

/// Sets `TCP_USER_TIMEOUT` to `timeout` on every TCP socket of this process that is not on
/// loopback (the host's own nodes, whose kernel acknowledges everything), now and every
/// [`SCAN_EVERY`] on a thread of its own, for the life of the process (call it once per
/// process: each call starts a thread). Linux only (elsewhere nothing is done).
pub fn bound_unacknowledged_tcp(timeout: Duration) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        let ms = timeout.as_millis().min(u32::MAX as u128) as libc::c_uint;
        set_on_own_sockets(ms);
        std::thread::Builder::new()
            .name("tcp-user-timeout".into())
            .spawn(move || loop {
                std::thread::sleep(SCAN_EVERY);
                set_on_own_sockets(ms);
            })?;
    }
    #[cfg(not(target_os = "linux"))]
    let _ = timeout;
    Ok(())
}

#[cfg(target_os = "linux")]
fn set_on_own_sockets(ms: libc::c_uint) {
    let Ok(dir) = std::fs::read_dir("/proc/self/fd") else {
        return;
    };
    for entry in dir.flatten() {
        let Some(fd) = entry
            .file_name()
            .to_str()
            .and_then(|s| s.parse::<libc::c_int>().ok())
        else {
            continue;
        };
        let is_socket = std::fs::read_link(entry.path())
            .is_ok_and(|t| t.to_string_lossy().starts_with("socket:"));
        if is_socket && is_remote_tcp(fd) {
            let mut cur: libc::c_uint = 0;
            let mut len = std::mem::size_of::<libc::c_uint>() as libc::socklen_t;
            // SAFETY: plain socket options on a descriptor of this process, with buffers of the
            // size given; an fd closed (or reused) meanwhile only makes the call fail or set the
            // same bound on another TCP socket of this process.
            let got = unsafe {
                libc::getsockopt(
                    fd,
                    libc::IPPROTO_TCP,
                    libc::TCP_USER_TIMEOUT,
                    (&mut cur as *mut libc::c_uint).cast(),
                    &mut len,
                )
            };
            if got == 0 && cur != ms {
                unsafe {
                    libc::setsockopt(
                        fd,
                        libc::IPPROTO_TCP,
                        libc::TCP_USER_TIMEOUT,
                        (&ms as *const libc::c_uint).cast(),
                        std::mem::size_of::<libc::c_uint>() as libc::socklen_t,
                    )
                };
            }
        }
    }
}

/// A TCP socket (IPv4 or IPv6) whose local address is not loopback: a listener on a room
/// address (the connections it accepts inherit the option) or a connection to another PC.
#[cfg(target_os = "linux")]
fn is_remote_tcp(fd: libc::c_int) -> bool {
    let int_opt = |opt: libc::c_int| -> Option<libc::c_int> {
        let mut v: libc::c_int = 0;
        let mut len = std::mem::size_of::<libc::c_int>() as libc::socklen_t;
        // SAFETY: as above.
        let r = unsafe {
            libc::getsockopt(
                fd,
                libc::SOL_SOCKET,
                opt,
                (&mut v as *mut libc::c_int).cast(),
                &mut len,
            )
        };
        (r == 0).then_some(v)
    };
    if int_opt(libc::SO_PROTOCOL) != Some(libc::IPPROTO_TCP) {
        return false;
    }
    // SAFETY: sockaddr_storage is plain data, large enough for any address.
    let mut addr: libc::sockaddr_storage = unsafe { std::mem::zeroed() };
    let mut len = std::mem::size_of::<libc::sockaddr_storage>() as libc::socklen_t;
    if unsafe {
        libc::getsockname(
            fd,
            (&mut addr as *mut libc::sockaddr_storage).cast(),
            &mut len,
        )
    } != 0
    {
        return false;
    }
    let ip: std::net::IpAddr = match addr.ss_family as libc::c_int {
        libc::AF_INET => {
            // SAFETY: the family says it is a sockaddr_in.
            let a =
                unsafe { &*(&addr as *const libc::sockaddr_storage).cast::<libc::sockaddr_in>() };
            std::net::Ipv4Addr::from(u32::from_be(a.sin_addr.s_addr)).into()
        }
        libc::AF_INET6 => {
            // SAFETY: the family says it is a sockaddr_in6.
            let a =
                unsafe { &*(&addr as *const libc::sockaddr_storage).cast::<libc::sockaddr_in6>() };
            let ip = std::net::Ipv6Addr::from(a.sin6_addr.s6_addr);
            ip.to_ipv4_mapped().map_or(ip.into(), Into::into)
        }
        _ => return false,
    };
    !ip.is_loopback()
}
