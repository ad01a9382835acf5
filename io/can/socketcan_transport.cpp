// SocketCAN raw sockets: classic and FD frames, acceptance filters, kernel receive timestamps
// (SO_TIMESTAMPNS), kernel drop counts (SO_RXQ_OVFL), controller error frames (bus-off, ...).
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>

#include "io/can/socket_message.h"
#include "io/can/transport.h"

namespace handrig::io {
namespace {

// Opens a raw socket bound to `iface`. A sink's socket receives nothing (no filters, no error
// frames): frames it never reads would only fill its buffer.
int OpenRaw(const std::string& iface, const SocketCanOptions& options, bool receive, TransportStats* stats) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (errno == EAFNOSUPPORT) throw CanUnavailable("AF_CAN not supported by this kernel");
    throw std::runtime_error(std::string("cannot open a SocketCAN socket: ") + std::strerror(errno));
  }
  auto fail = [&](const std::string& what) {
    const int e = errno;
    ::close(fd);
    return std::runtime_error("can:" + iface + ": " + what + ": " + std::strerror(e));
  };
  if (iface.size() >= IFNAMSIZ) {
    ::close(fd);
    throw std::invalid_argument("can:" + iface + ": interface name too long");
  }
  const unsigned index = if_nametoindex(iface.c_str());
  if (index == 0) {
    const int e = errno;
    ::close(fd);
    throw CanUnavailable("can:" + iface + ": no such CAN interface (" + std::strerror(e) + ")");
  }
  const int one = 1;
  if (options.fd && setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) != 0) {
    throw fail("CAN FD frames not supported");
  }
  if (receive && options.errors) {
    const can_err_mask_t mask = CAN_ERR_MASK;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0) throw fail("error filter");
  }
  if (!receive) {
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0) != 0) throw fail("receive filter");
  } else if (!options.filters.empty()) {
    std::vector<can_filter> filters;
    for (const auto& [id, mask] : options.filters) filters.push_back({id, mask});
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
      throw fail("acceptance filters");
    }
  }
  if (receive) {
    if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0) throw fail("kernel timestamps");
    if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0) throw fail("drop counts");
    if (options.receive_buffer_frames > 0) {
      // The kernel doubles what it is given (bookkeeping overhead): ask for half.
      const int64_t want = int64_t{options.receive_buffer_frames} * kSocketCanBytesPerFrame / 2;
      const int half = static_cast<int>(std::min<int64_t>(want, std::numeric_limits<int>::max() / 2));
      if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &half, sizeof half) != 0 &&
          setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &half, sizeof half) != 0) {
        throw fail("receive buffer");
      }
    }
    int granted = 0;
    socklen_t size = sizeof granted;
    if (getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &granted, &size) == 0 && stats) stats->receive_buffer_bytes = granted;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) throw fail("bind");
  return fd;
}

CanFrame FromKernel(const canfd_frame& k, bool fd) {
  CanFrame f;
  if (k.can_id & CAN_ERR_FLAG) {
    f.flags |= kCanError;
    f.id = k.can_id & CAN_ERR_MASK;
  } else if (k.can_id & CAN_EFF_FLAG) {
    f.flags |= kCanExtended;
    f.id = k.can_id & CAN_EFF_MASK;
  } else {
    f.id = k.can_id & CAN_SFF_MASK;
  }
  if (k.can_id & CAN_RTR_FLAG) f.flags |= kCanRemote;
  if (fd) {
    f.flags |= kCanFd;
    if (k.flags & CANFD_BRS) f.flags |= kCanBrs;
    if (k.flags & CANFD_ESI) f.flags |= kCanEsi;
  }
  f.len = std::min<uint8_t>(k.len, fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
  if (!f.remote()) std::memcpy(f.data.data(), k.data, f.len);
  return f;
}

class SocketCanSource final : public CanSource {
 public:
  SocketCanSource(const std::string& iface, const SocketCanOptions& options)
      : iface_(iface), fd_(OpenRaw(iface, options, true, &stats_)) {}
  ~SocketCanSource() override { ::close(fd_); }

  bool Receive(std::vector<CanFrame>& out, int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return true;
    for (int n = 0; n < 1024; ++n) {
      canfd_frame k{};
      alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t))];
      iovec iov{&k, sizeof k};
      msghdr msg = MessageHeader(iov, control);
      const ssize_t got = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (got < 0) {
        // A live stream survives its interface going down (ENETDOWN) or away: say so, go on.
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
          stats_.last_error = description() + ": " + std::strerror(errno);
        }
        break;
      }
      if (got != CAN_MTU && got != CANFD_MTU) continue;  // not a frame we know
      CanFrame f = FromKernel(k, got == CANFD_MTU);
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SCM_TIMESTAMPNS) {
          f.timestamp_ns = TimestampNs(*c);
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          uint32_t drops;
          std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
          stats_.kernel_drops = drops;  // the kernel's running total for this socket
        }
      }
      if (f.timestamp_ns == 0) f.timestamp_ns = RealtimeNs();
      out.push_back(f);
      ++stats_.frames;
    }
    return true;
  }
  bool live() const override { return true; }
  const TransportStats& stats() const override { return stats_; }
  std::string description() const override { return "can:" + iface_; }

 private:
  std::string iface_;
  TransportStats stats_;  // before fd_: opening fills in the receive buffer size
  int fd_;
};

class SocketCanSink final : public CanSink {
 public:
  SocketCanSink(const std::string& iface, const SocketCanOptions& options)
      : iface_(iface), fd_(OpenRaw(iface, options, false, nullptr)), fd_enabled_(options.fd) {}
  ~SocketCanSink() override { ::close(fd_); }

  // A call's frames go out in one sendmmsg (one frame per message): a reader is woken once per
  // burst, as with a cannelloni datagram, instead of once per frame.
  void Send(std::span<const CanFrame> frames) override {
    constexpr size_t kBatch = 64;
    std::array<canfd_frame, kBatch> k;
    std::array<iovec, kBatch> iov;
    std::array<mmsghdr, kBatch> msgs;
    for (size_t first = 0; first < frames.size(); first += kBatch) {
      const size_t n = std::min(kBatch, frames.size() - first);
      for (size_t i = 0; i < n; ++i) {
        const CanFrame& f = frames[first + i];
        k[i] = canfd_frame{};
        k[i].can_id = f.id & (f.error() ? CAN_ERR_MASK : f.extended() ? CAN_EFF_MASK : CAN_SFF_MASK);
        if (f.error()) k[i].can_id |= CAN_ERR_FLAG;  // a replayed log's error frames (vcan carries them)
        else if (f.extended()) k[i].can_id |= CAN_EFF_FLAG;
        if (f.remote()) k[i].can_id |= CAN_RTR_FLAG;
        k[i].len = std::min<uint8_t>(f.len, f.fd() ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
        if (f.fd()) {
          if (!fd_enabled_) throw std::runtime_error(description() + ": CAN FD frame on a classic socket");
          if (f.flags & kCanBrs) k[i].flags |= CANFD_BRS;
          if (f.flags & kCanEsi) k[i].flags |= CANFD_ESI;
        }
        if (!f.remote()) std::memcpy(k[i].data, f.data.data(), k[i].len);
        iov[i] = {&k[i], f.fd() ? CANFD_MTU : CAN_MTU};
        msgs[i] = mmsghdr{};
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
      }
      // A full transmit queue (ENOBUFS) drains at the bus rate: wait a little, then give up on
      // the frame at its head.
      size_t done = 0;
      int waits = 0;
      while (done < n) {
        const int sent = ::sendmmsg(fd_, msgs.data() + done, static_cast<unsigned>(n - done), 0);
        if (sent > 0) {
          done += sent;
          stats_.frames += sent;
          waits = 0;
          continue;
        }
        if ((errno == ENOBUFS || errno == EAGAIN || errno == EINTR) && ++waits < 20) {
          pollfd p{fd_, POLLOUT, 0};
          ::poll(&p, 1, 1);
          continue;
        }
        ++stats_.send_failures;
        stats_.last_error = description() + ": " + std::strerror(errno);
        ++done;
        waits = 0;
      }
    }
  }
  void Close() override {}
  const TransportStats& stats() const override { return stats_; }
  std::string description() const override { return "can:" + iface_; }

 private:
  std::string iface_;
  int fd_;
  bool fd_enabled_;
  TransportStats stats_;
};

}  // namespace

int SocketCanMtu(const std::string& iface) {
  if (iface.empty() || iface.size() >= IFNAMSIZ || iface.find('/') != std::string::npos || iface[0] == '.') return 0;
  std::ifstream in("/sys/class/net/" + iface + "/mtu");
  int mtu = 0;
  return in >> mtu ? mtu : 0;
}

std::unique_ptr<CanSource> OpenSocketCanSource(const std::string& iface, const SocketCanOptions& options) {
  return std::make_unique<SocketCanSource>(iface, options);
}

std::unique_ptr<CanSink> OpenSocketCanSink(const std::string& iface, const SocketCanOptions& options) {
  return std::make_unique<SocketCanSink>(iface, options);
}

}  // namespace handrig::io
