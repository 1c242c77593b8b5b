//! Kernel timestamps of UDP datagrams (Linux SO_TIMESTAMPNS and
//! SO_TIMESTAMPING): when a telegram really arrived or left, whatever the
//! delay before the thread that handles it runs.

use std::net::UdpSocket;
use std::time::Duration;

/// A CLOCK_REALTIME instant in nanoseconds (the clock of kernel packet stamps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Stamp(i128);

impl Stamp {
    pub fn now() -> Stamp {
        let d = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
        Stamp(d.as_nanos() as i128)
    }

    pub fn plus(self, d: Duration) -> Stamp {
        Stamp(self.0 + d.as_nanos() as i128)
    }

    /// `self − other` in nanoseconds.
    pub fn minus(self, other: Stamp) -> i128 {
        self.0 - other.0
    }
}

/// Asks the kernel to stamp each received datagram (SO_TIMESTAMPNS) and
/// each sent one (SO_TIMESTAMPING, software transmit stamps).
pub fn enable_stamps(socket: &UdpSocket) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let one: libc::c_int = 1;
        // SAFETY: valid fd and option value of the right size.
        let tx: libc::c_int = (libc::SOF_TIMESTAMPING_TX_SOFTWARE
            | libc::SOF_TIMESTAMPING_SOFTWARE
            | libc::SOF_TIMESTAMPING_OPT_TSONLY) as libc::c_int;
        for (opt, val) in [(libc::SO_TIMESTAMPNS, &one), (libc::SO_TIMESTAMPING, &tx)] {
            // SAFETY: valid fd and option value of the right size.
            unsafe {
                libc::setsockopt(
                    socket.as_raw_fd(),
                    libc::SOL_SOCKET,
                    opt,
                    val as *const libc::c_int as *const libc::c_void,
                    size_of::<libc::c_int>() as libc::socklen_t,
                );
            }
        }
    }
}

/// The kernel's arrival stamp (SCM_TIMESTAMPNS) among the control messages
/// that `recvmsg` wrote for `msg`, if there is one.
#[cfg(target_os = "linux")]
fn arrival_stamp(msg: &libc::msghdr) -> Option<Stamp> {
    let mut stamp = None;
    // SAFETY: walking the control messages the kernel wrote into the
    // buffer `msg` points to, which outlives `msg`.
    unsafe {
        let mut c = libc::CMSG_FIRSTHDR(msg);
        while !c.is_null() {
            if (*c).cmsg_level == libc::SOL_SOCKET && (*c).cmsg_type == libc::SCM_TIMESTAMPNS {
                let ts = std::ptr::read_unaligned(libc::CMSG_DATA(c) as *const libc::timespec);
                stamp = Some(Stamp(ts.tv_sec as i128 * 1_000_000_000 + ts.tv_nsec as i128));
            }
            c = libc::CMSG_NXTHDR(msg, c);
        }
    }
    stamp
}

/// Receives one datagram with its kernel arrival stamp (now, if none).
pub fn recv_stamped(socket: &UdpSocket, buf: &mut [u8]) -> std::io::Result<(usize, Stamp)> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let mut iov = libc::iovec { iov_base: buf.as_mut_ptr() as *mut libc::c_void, iov_len: buf.len() };
        let mut control = [0u64; 16];
        // SAFETY: msghdr is plain data; the pointers live for the call.
        let mut msg: libc::msghdr = unsafe { std::mem::zeroed() };
        msg.msg_iov = &mut iov;
        msg.msg_iovlen = 1;
        msg.msg_control = control.as_mut_ptr() as *mut libc::c_void;
        msg.msg_controllen = size_of_val(&control) as _;
        // SAFETY: fd valid, msg set up above.
        let n = unsafe { libc::recvmsg(socket.as_raw_fd(), &mut msg, 0) };
        if n < 0 {
            return Err(std::io::Error::last_os_error());
        }
        let stamp = arrival_stamp(&msg);
        Ok((n as usize, stamp.unwrap_or_else(Stamp::now)))
    }
    #[cfg(not(target_os = "linux"))]
    {
        let (n, _) = socket.recv_from(buf)?;
        Ok((n, Stamp::now()))
    }
}

/// The kernel's transmit stamp of the datagram just sent, if the kernel
/// made one (read from the socket's error queue, without waiting).
pub fn tx_stamp(socket: &UdpSocket) -> Option<Stamp> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let mut data = [0u8; 64];
        let mut iov = libc::iovec { iov_base: data.as_mut_ptr() as *mut libc::c_void, iov_len: data.len() };
        let mut control = [0u64; 32];
        let mut found = None;
        // Drain the error queue; the last stamp is the latest datagram's.
        for _ in 0..8 {
            // SAFETY: msghdr is plain data; the pointers live for the call.
            let mut msg: libc::msghdr = unsafe { std::mem::zeroed() };
            msg.msg_iov = &mut iov;
            msg.msg_iovlen = 1;
            msg.msg_control = control.as_mut_ptr() as *mut libc::c_void;
            msg.msg_controllen = size_of_val(&control) as _;
            // SAFETY: fd valid, msg set up above.
            let n = unsafe { libc::recvmsg(socket.as_raw_fd(), &mut msg, libc::MSG_ERRQUEUE | libc::MSG_DONTWAIT) };
            if n < 0 {
                break;
            }
            // SAFETY: walking the control messages the kernel wrote.
            unsafe {
                let mut c = libc::CMSG_FIRSTHDR(&msg);
                while !c.is_null() {
                    if (*c).cmsg_level == libc::SOL_SOCKET && (*c).cmsg_type == libc::SCM_TIMESTAMPING {
                        let ts = std::ptr::read_unaligned(libc::CMSG_DATA(c) as *const libc::timespec);
                        if ts.tv_sec != 0 || ts.tv_nsec != 0 {
                            found = Some(Stamp(ts.tv_sec as i128 * 1_000_000_000 + ts.tv_nsec as i128));
                        }
                    }
                    c = libc::CMSG_NXTHDR(&msg, c);
                }
            }
        }
        found
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = socket;
        None
    }
}

/// A duration from nanoseconds (0 when negative).
pub fn nanos(ns: i128) -> Duration {
    Duration::from_nanos(ns.max(0) as u64)
}

/// Receives one datagram with its sender and kernel arrival stamp.
pub fn recv_from_stamped(socket: &UdpSocket, buf: &mut [u8]) -> std::io::Result<(usize, std::net::SocketAddr, Stamp)> {
    #[cfg(target_os = "linux")]
    {
        use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, SocketAddrV4, SocketAddrV6};
        use std::os::fd::AsRawFd;
        let mut iov = libc::iovec { iov_base: buf.as_mut_ptr() as *mut libc::c_void, iov_len: buf.len() };
        let mut control = [0u64; 16];
        // SAFETY: plain data structures, filled by the kernel below.
        let mut name: libc::sockaddr_storage = unsafe { std::mem::zeroed() };
        // SAFETY: as above.
        let mut msg: libc::msghdr = unsafe { std::mem::zeroed() };
        msg.msg_name = &mut name as *mut libc::sockaddr_storage as *mut libc::c_void;
        msg.msg_namelen = size_of::<libc::sockaddr_storage>() as libc::socklen_t;
        msg.msg_iov = &mut iov;
        msg.msg_iovlen = 1;
        msg.msg_control = control.as_mut_ptr() as *mut libc::c_void;
        msg.msg_controllen = size_of_val(&control) as _;
        // SAFETY: fd valid, msg set up above.
        let n = unsafe { libc::recvmsg(socket.as_raw_fd(), &mut msg, 0) };
        if n < 0 {
            return Err(std::io::Error::last_os_error());
        }
        let from = match name.ss_family as libc::c_int {
            libc::AF_INET => {
                // SAFETY: the kernel wrote a sockaddr_in.
                let a = unsafe { *(&name as *const libc::sockaddr_storage as *const libc::sockaddr_in) };
                SocketAddr::V4(SocketAddrV4::new(
                    Ipv4Addr::from(u32::from_be(a.sin_addr.s_addr)),
                    u16::from_be(a.sin_port),
                ))
            }
            libc::AF_INET6 => {
                // SAFETY: the kernel wrote a sockaddr_in6.
                let a = unsafe { *(&name as *const libc::sockaddr_storage as *const libc::sockaddr_in6) };
                SocketAddr::V6(SocketAddrV6::new(
                    Ipv6Addr::from(a.sin6_addr.s6_addr),
                    u16::from_be(a.sin6_port),
                    a.sin6_flowinfo,
                    a.sin6_scope_id,
                ))
            }
            _ => return Err(std::io::Error::other("datagram from an unknown address family")),
        };
        let stamp = arrival_stamp(&msg);
        Ok((n as usize, from, stamp.unwrap_or_else(Stamp::now)))
    }
    #[cfg(not(target_os = "linux"))]
    {
        let (n, from) = socket.recv_from(buf)?;
        Ok((n, from, Stamp::now()))
    }
}

/// Asks the kernel to stamp each received datagram (SO_TIMESTAMPNS) only.
pub fn enable_rx_stamps(socket: &UdpSocket) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let one: libc::c_int = 1;
        // SAFETY: valid fd and option value of the right size.
        unsafe {
            libc::setsockopt(
                socket.as_raw_fd(),
                libc::SOL_SOCKET,
                libc::SO_TIMESTAMPNS,
                &one as *const libc::c_int as *const libc::c_void,
                size_of::<libc::c_int>() as libc::socklen_t,
            );
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = socket;
}
