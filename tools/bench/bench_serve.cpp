// handrig serve under load, on loopback, in one process: model downloads per second for C
// concurrent keep-alive clients against a bare-TCP baseline sending the same bytes in the same
// run, and live pose fan-out to N Server-Sent-Event clients (latency from publish to receipt,
// against N = 1 measured in the same run).
//   bench_serve [--seconds 3] [--clients 1,8,32,128] [--live 1,10,100,250] [--rate 240] [--models DIR]
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tests/raw_http.h"
#include "tools/serve/http_server.h"
#include "tools/serve/model_index.h"
#include "tools/serve/pose_hub.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace handrig::serve;

namespace {

int64_t RealtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// The server tests' loopback client, with Nagle off: a request leaves at once.
int Connect(uint16_t port) {
  const int fd = handrig::test::Connect(port);
  const int one = 1;
  if (fd >= 0) ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

// One keep-alive client: GET target again and again; a response is complete when its
// Content-Length bytes of body have arrived. Returns false on any protocol surprise.
struct DownloadStats {
  uint64_t responses = 0, bytes = 0;
  std::vector<double> latency_ms;
  bool failed = false;
};

void DownloadLoop(uint16_t port, const std::string& request, Clock::time_point end, DownloadStats* st) {
  const int fd = Connect(port);
  if (fd < 0) {
    st->failed = true;
    return;
  }
  std::vector<char> buf(1 << 20);
  while (Clock::now() < end) {
    const auto t0 = Clock::now();
    if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
      st->failed = true;
      break;
    }
    std::string head;
    size_t body_left = SIZE_MAX, got = 0;
    while (body_left) {
      const ssize_t n = ::recv(fd, buf.data(), body_left == SIZE_MAX ? 4096 : std::min(buf.size(), body_left), 0);
      if (n <= 0) {
        st->failed = true;
        break;
      }
      got += static_cast<size_t>(n);
      if (body_left == SIZE_MAX) {
        head.append(buf.data(), static_cast<size_t>(n));
        const size_t e = head.find("\r\n\r\n");
        if (e == std::string::npos) continue;
        const size_t cl = head.find("Content-Length: ");
        if (head.compare(0, 12, "HTTP/1.1 200") != 0 && head.compare(0, 12, "HTTP/1.1 304") != 0) {
          st->failed = true;
          break;
        }
        const size_t length = cl == std::string::npos || head.compare(0, 12, "HTTP/1.1 304") == 0
                                  ? 0 : std::stoull(head.substr(cl + 16));
        const size_t have = head.size() - (e + 4);
        body_left = length - std::min(length, have);
      } else {
        body_left -= static_cast<size_t>(n);
      }
    }
    if (st->failed) break;
    st->bytes += got;
    ++st->responses;
    st->latency_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  ::close(fd);
}

struct DownloadResult {
  double per_second = 0, mb_per_second = 0, p50_ms = 0, p99_ms = 0;
  bool failed = false;
};

DownloadResult Downloads(uint16_t port, const std::string& request, int clients, double seconds) {
  std::vector<DownloadStats> stats(clients);
  std::vector<std::thread> threads;
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  for (int i = 0; i < clients; ++i) threads.emplace_back(DownloadLoop, port, request, end, &stats[i]);
  for (auto& t : threads) t.join();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  DownloadResult r;
  std::vector<double> lat;
  uint64_t n = 0, bytes = 0;
  for (auto& s : stats) {
    n += s.responses;
    bytes += s.bytes;
    r.failed |= s.failed;
    lat.insert(lat.end(), s.latency_ms.begin(), s.latency_ms.end());
  }
  r.per_second = n / wall;
  r.mb_per_second = bytes / wall / 1e6;
  r.p50_ms = Percentile(lat, 0.5);
  r.p99_ms = Percentile(lat, 0.99);
  return r;
}

// The baseline: a bare TCP server that answers every request line with the same bytes
// (a fixed header + the model), one thread per connection, no parsing beyond "\r\n\r\n".
class BareServer {
 public:
  explicit BareServer(std::string response) : response_(std::move(response)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::listen(fd_, 1024);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    accept_ = std::thread([this] {
      while (true) {
        const int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (c < 0) return;
        std::lock_guard lock(mutex_);
        conns_.emplace_back([this, c] {
          const int one = 1;
          ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
          std::string in;
          char buf[4096];
          while (true) {
            const ssize_t n = ::recv(c, buf, sizeof buf, 0);
            if (n <= 0) break;
            in.append(buf, static_cast<size_t>(n));
            size_t e;
            while ((e = in.find("\r\n\r\n")) != std::string::npos) {
              in.erase(0, e + 4);
              size_t off = 0;
              while (off < response_.size()) {
                const ssize_t w = ::send(c, response_.data() + off, response_.size() - off, MSG_NOSIGNAL);
                if (w <= 0) break;
                off += static_cast<size_t>(w);
              }
            }
          }
          ::close(c);
        });
      }
    });
  }
  ~BareServer() {
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
    accept_.join();
    for (auto& t : conns_) t.join();
  }
  uint16_t port() const { return port_; }

 private:
  std::string response_;
  int fd_ = -1;
  uint16_t port_ = 0;
  std::thread accept_;
  std::mutex mutex_;
  std::vector<std::thread> conns_;
};

// A pose event the size of a real one (25 joints: 75 + 100 floats).
std::string FakePoseEvent(uint64_t seq, int64_t sent_ns) {
  std::string e = "event: pose\nid: " + std::to_string(seq) + "\ndata: {\"seq\":" + std::to_string(seq) +
                  ",\"t\":0.0,\"sent_ns\":" + std::to_string(sent_ns) + ",\"sample\":0,\"dropouts\":0,\"translations\":[";
  for (int i = 0; i < 75; ++i) e += (i ? "," : "") + std::string("0.01234567");
  e += "],\"rotations\":[";
  for (int i = 0; i < 100; ++i) e += (i ? "," : "") + std::string("-0.1234567");
  return e + "]}\n\n";
}

struct FanoutResult {
  double p50_ms = 0, p99_ms = 0, delivered = 0;  // delivered: events received / (published x clients)
  int connected = 0;
};

FanoutResult Fanout(uint16_t port, PoseHub& hub, int clients, double rate_hz, double seconds) {
  std::vector<int> fds;
  for (int i = 0; i < clients; ++i) {
    const int fd = Connect(port);
    if (fd < 0) break;
    const std::string req = "GET /live HTTP/1.1\r\nHost: bench\r\n\r\n";
    ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    fds.push_back(fd);
  }
  FanoutResult r;
  r.connected = static_cast<int>(fds.size());
  std::atomic<bool> done{false};
  std::vector<double> latency_ms;
  const int64_t start_ns = RealtimeNs();  // the hub's last pose from an earlier run is not counted
  uint64_t received = 0;
  // One reader for every client socket (poll), as a load generator that does not need N cores.
  std::thread reader([&] {
    std::vector<std::string> pending(fds.size());
    std::vector<pollfd> p(fds.size());
    for (size_t i = 0; i < fds.size(); ++i) p[i] = {fds[i], POLLIN, 0};
    char buf[65536];
    while (!done) {
      if (::poll(p.data(), p.size(), 50) <= 0) continue;
      const int64_t now = RealtimeNs();
      for (size_t i = 0; i < p.size(); ++i) {
        if (!(p[i].revents & POLLIN)) continue;
        const ssize_t n = ::recv(fds[i], buf, sizeof buf, 0);
        if (n <= 0) {
          p[i].fd = -1;
          continue;
        }
        pending[i].append(buf, static_cast<size_t>(n));
        size_t pos;
        while ((pos = pending[i].find("\n\n")) != std::string::npos) {
          const size_t s = pending[i].find("\"sent_ns\":");
          if (s != std::string::npos && s < pos) {
            const int64_t sent = std::stoll(pending[i].substr(s + 10));
            if (sent >= start_ns) {
              latency_ms.push_back((now - sent) * 1e-6);
              ++received;
            }
          }
          pending[i].erase(0, pos + 2);
        }
      }
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let every subscription start
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const auto t0 = Clock::now();
  uint64_t published = 0;
  while (Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    auto pose = std::make_shared<LivePose>();
    pose->seq = ++published + 1000000ull * clients;  // never below what a client already saw
    pose->sent_ns = RealtimeNs();
    pose->event = FakePoseEvent(pose->seq, pose->sent_ns);
    hub.Publish(pose);
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(period * double(published)));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  done = true;
  reader.join();
  for (int fd : fds) ::close(fd);
  r.p50_ms = Percentile(latency_ms, 0.5);
  r.p99_ms = Percentile(latency_ms, 0.99);
  r.delivered = fds.empty() ? 0 : double(received) / (double(published) * fds.size());
  return r;
}

std::vector<int> ParseList(const std::string& s) {
  std::vector<int> out;
  size_t start = 0;
  while (start < s.size()) {
    const size_t end = std::min(s.find(',', start), s.size());
    out.push_back(std::stoi(s.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

int Shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("handrig serve on loopback: downloads/s vs bare TCP, live fan-out latency vs one client");
  double seconds = 3, rate = 240;
  int threads = 2;
  std::string clients_list = "1,8,32,128", live_list = "1,10,100,250", models, handrig = HANDRIG_BIN_PATH;
  app.add_option("--seconds", seconds, "seconds per measurement")->check(CLI::Range(0.5, 60.0));
  app.add_option("--clients", clients_list, "concurrent download clients, comma-separated");
  app.add_option("--live", live_list, "live-stream clients, comma-separated");
  app.add_option("--rate", rate, "poses published per second")->check(CLI::Range(1.0, 5000.0));
  app.add_option("--threads", threads, "server I/O threads")->check(CLI::Range(1, 64));
  app.add_option("--models", models, "a MODELS_DIR with alice.glb (default: generate and rig one)");
  app.add_option("--handrig", handrig, "the handrig binary (to make the default model)");
  CLI11_PARSE(app, argc, argv);

  fs::path dir = models;
  if (models.empty()) {
    dir = fs::temp_directory_path() / ("handrig-bench-serve-" + std::to_string(getpid()));
    fs::create_directories(dir);
    if (Shell(handrig + " -q generate -o " + (dir / "scan.ply").string() + " --vertices 300000") != 0 ||
        Shell(handrig + " -q rig " + (dir / "scan.ply").string() + " -o " + (dir / "alice.glb").string() + " --target-vertices 30000") != 0) {
      std::fprintf(stderr, "bench_serve: could not make a model with %s\n", handrig.c_str());
      return 1;
    }
    fs::remove(dir / "scan.ply");
  }
  ModelIndex index(dir);
  PoseHub hub;
  hub.SetHello("event: hello\ndata: {}\n\n");
  ServerOptions o;
  o.port = 0;
  o.threads = threads;
  o.requests_per_second = 0;  // the limits are for hostile clients, not for the benchmark's
  o.max_connections = o.max_connections_per_client = 4096;
  o.max_live_clients = 4096;
  Server server(o, index, &hub, "alice", {}, "not needed");
  server.Start();

  std::printf("handrig serve on loopback, %d I/O threads, %u cores, %.1f s per cell\n\n", threads,
              std::thread::hardware_concurrency(), seconds);
  std::printf("downloads (keep-alive GET, whole file) vs a bare TCP server sending the same bytes:\n");
  std::printf("%-22s %8s %8s %10s %10s %9s %9s %8s %9s\n", "file", "bytes", "clients", "dl/s", "MB/s", "p50 ms", "p99 ms",
              "bare/s", "vs bare");
  for (const std::string name : {"alice.playback.glb", "alice.glb"}) {
    if (!fs::exists(dir / name)) continue;
    std::ifstream in(dir / name, std::ios::binary);
    const std::string bytes(std::istreambuf_iterator<char>(in), {});
    BareServer bare("HTTP/1.1 200 OK\r\nContent-Type: model/gltf-binary\r\nContent-Length: " + std::to_string(bytes.size()) +
                    "\r\n\r\n" + bytes);
    const std::string req = "GET /models/" + name + " HTTP/1.1\r\nHost: bench\r\n\r\n";
    for (int c : ParseList(clients_list)) {
      const DownloadResult s = Downloads(server.port(), req, c, seconds);
      const DownloadResult b = Downloads(bare.port(), req, c, seconds);
      std::printf("%-22s %8zu %8d %10.0f %10.1f %9.2f %9.2f %8.0f %8.2fx%s\n", name.c_str(), bytes.size(), c, s.per_second,
                  s.mb_per_second, s.p50_ms, s.p99_ms, b.per_second, b.per_second > 0 ? s.per_second / b.per_second : 0,
                  s.failed || b.failed ? "  (errors)" : "");
      std::fflush(stdout);
    }
  }
  {
    // Revalidation: If-None-Match -> 304, the per-request cost without the body.
    const auto snap = index.Snapshot();
    const ModelEntry* e = snap->Find("alice");
    const std::string req = "GET /models/alice.glb HTTP/1.1\r\nHost: bench\r\nIf-None-Match: " + (e ? e->etag : "") + "\r\n\r\n";
    const DownloadResult s = Downloads(server.port(), req, 8, seconds);
    std::printf("%-22s %8s %8d %10.0f %10s %9.2f %9.2f\n", "alice.glb (304)", "0", 8, s.per_second, "-", s.p50_ms, s.p99_ms);
  }

  std::printf("\nlive fan-out at %.0f poses/s (%zu-byte events), publish -> received by the client:\n", rate,
              FakePoseEvent(1, 0).size());
  std::printf("%8s %10s %9s %9s %11s %10s\n", "clients", "connected", "p50 ms", "p99 ms", "delivered", "added p50");
  double base = -1;
  for (int n : ParseList(live_list)) {
    const FanoutResult f = Fanout(server.port(), hub, n, rate, seconds);
    if (base < 0) base = f.p50_ms;
    std::printf("%8d %10d %9.3f %9.3f %10.1f%% %+9.3f\n", n, f.connected, f.p50_ms, f.p99_ms, 100 * f.delivered, f.p50_ms - base);
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  server.Stop();
  if (models.empty()) fs::remove_all(dir);
  return 0;
}
