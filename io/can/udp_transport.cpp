// cannelloni v2 over UDP: a receiver bound to HOST:PORT and a sender to HOST:PORT.
#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "io/can/cannelloni.h"
#include "io/can/socket_message.h"
#include "io/can/transport.h"

namespace handrig::io {
namespace {

struct AddressList {
  addrinfo* list = nullptr;
  ~AddressList() {
    if (list) freeaddrinfo(list);
  }
};

void Resolve(const std::string& host, uint16_t port, bool passive, AddressList& out) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = passive ? AI_PASSIVE : 0;
  const std::string service = std::to_string(port);
  const int rc = getaddrinfo(host.empty() ? nullptr : host.c_str(), service.c_str(), &hints, &out.list);
  if (rc != 0 || !out.list) {
    throw std::runtime_error("cannot resolve UDP host '" + host + "': " + gai_strerror(rc));
  }
}

std::string Describe(const std::string& host, uint16_t port) { return "udp:" + host + ":" + std::to_string(port); }

// A datagram socket on the first of HOST:PORT's addresses that `use(fd, address)` takes (binds
// to, or keeps as the destination); throws "cannot VERB udp:HOST:PORT" with the last error.
template <typename Use>
int OpenSocket(const std::string& host, uint16_t port, bool passive, const char* verb, Use use) {
  AddressList addrs;
  Resolve(host, port, passive, addrs);
  int err = 0;
  for (addrinfo* a = addrs.list; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      err = errno;
      continue;
    }
    if (use(fd, *a)) return fd;
    err = errno;
    ::close(fd);
  }
  throw std::runtime_error(std::string("cannot ") + verb + " " + Describe(host, port) + ": " + std::strerror(err));
}

class UdpSourceImpl final : public UdpSource {
 public:
  UdpSourceImpl(const std::string& host, uint16_t port) : host_(host) {
    fd_ = OpenSocket(host, port, true, "bind", [](int fd, const addrinfo& a) {
      // No SO_REUSEADDR: a second receiver on the same port must fail loudly, not share it.
      const int one = 1;
      setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);  // kernel receive time
      const int rcvbuf = 4 << 20;
      setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
      return ::bind(fd, a.ai_addr, a.ai_addrlen) == 0;
    });
    sockaddr_storage local{};
    socklen_t len = sizeof local;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len);
    port_ = ntohs(local.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&local)->sin6_port
                                              : reinterpret_cast<sockaddr_in*>(&local)->sin_port);
  }
  ~UdpSourceImpl() override {
    if (fd_ >= 0) ::close(fd_);
  }

  bool Receive(std::vector<CanFrame>& out, int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready <= 0) return true;  // timeout or EINTR (a signal asks the caller to stop)
    for (int n = 0; n < 256; ++n) {
      alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
      iovec iov{buffer_, sizeof buffer_};
      msghdr msg = MessageHeader(iov, control);
      const ssize_t got = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (got < 0) break;
      int64_t ts = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) ts = TimestampNs(*c);
      }
      if (ts == 0) ts = RealtimeNs();
      ++stats_.datagrams;
      const size_t before = out.size();
      const bool truncated = msg.msg_flags & MSG_TRUNC;
      const auto dg = DecodeCannelloni(std::span<const uint8_t>(buffer_, static_cast<size_t>(got)), ts, out);
      if (truncated || !dg.error.empty()) {
        out.resize(before);
        ++stats_.bad_datagrams;
        stats_.last_error = "datagram " + std::to_string(stats_.datagrams) + " on " + description() + ": " +
                            (truncated ? std::string("larger than 64 KiB") : dg.error);
        continue;
      }
      if (have_sequence_ && dg.sequence != static_cast<uint8_t>(last_sequence_ + 1)) ++stats_.datagram_sequence_gaps;
      have_sequence_ = true;
      last_sequence_ = dg.sequence;
      stats_.frames += out.size() - before;
    }
    return true;
  }
  bool live() const override { return true; }
  const TransportStats& stats() const override { return stats_; }
  std::string description() const override { return Describe(host_, port_); }
  uint16_t local_port() const override { return port_; }

 private:
  std::string host_;
  uint16_t port_ = 0;
  int fd_ = -1;
  bool have_sequence_ = false;
  uint8_t last_sequence_ = 0;
  uint8_t buffer_[65536];
  TransportStats stats_;
};

class UdpSink final : public CanSink {
 public:
  UdpSink(const std::string& host, uint16_t port) : host_(host), port_(port) {
    if (port == 0) throw std::invalid_argument("udp sink needs a port: udp:HOST:PORT");
    fd_ = OpenSocket(host, port, false, "open", [this](int, const addrinfo& a) {
      // Unconnected: sendto() never reports ICMP "port unreachable" from an absent receiver.
      std::memcpy(&address_, a.ai_addr, a.ai_addrlen);
      address_len_ = a.ai_addrlen;
      return true;
    });
  }
  ~UdpSink() override {
    if (fd_ >= 0) ::close(fd_);
  }
  void Send(std::span<const CanFrame> frames) override {
    while (!frames.empty()) {
      const size_t n = EncodeCannelloni(frames, sequence_++, datagram_);
      if (::sendto(fd_, datagram_.data(), datagram_.size(), 0, reinterpret_cast<const sockaddr*>(&address_),
                   address_len_) < 0) {
        stats_.send_failures += n;
        stats_.last_error = description() + ": " + std::strerror(errno);
      } else {
        ++stats_.datagrams;
        stats_.frames += n;
      }
      frames = frames.subspan(n);
    }
  }
  void Close() override {}
  const TransportStats& stats() const override { return stats_; }
  std::string description() const override { return Describe(host_, port_); }

 private:
  std::string host_;
  uint16_t port_;
  int fd_ = -1;
  sockaddr_storage address_{};
  socklen_t address_len_ = 0;
  uint8_t sequence_ = 0;
  std::vector<uint8_t> datagram_;
  TransportStats stats_;
};

}  // namespace

std::unique_ptr<UdpSource> OpenUdpSource(const std::string& host, uint16_t port) {
  return std::make_unique<UdpSourceImpl>(host, port);
}

std::unique_ptr<CanSink> OpenUdpSink(const std::string& host, uint16_t port) {
  return std::make_unique<UdpSink>(host, port);
}

}  // namespace handrig::io
