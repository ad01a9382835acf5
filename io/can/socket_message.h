// What the UDP and SocketCAN sources both read a message with: one recvmsg buffer plus room for
// the kernel's ancillary data, and the receive time (SO_TIMESTAMPNS) that data carries.
#pragma once

#include <sys/socket.h>
#include <sys/uio.h>

#include <cstdint>
#include <cstring>
#include <ctime>
#include <span>

namespace handrig::io {

// A recvmsg header over `iov` (one buffer) and `control` (alignas(cmsghdr)); both must outlive it.
inline msghdr MessageHeader(iovec& iov, std::span<char> control) {
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control.data();
  msg.msg_controllen = control.size();
  return msg;
}

// The SCM_TIMESTAMPNS control message's time, in ns since the epoch.
inline int64_t TimestampNs(const cmsghdr& c) {
  timespec t;
  std::memcpy(&t, CMSG_DATA(&c), sizeof t);
  return int64_t{t.tv_sec} * 1000000000 + t.tv_nsec;
}

}  // namespace handrig::io
