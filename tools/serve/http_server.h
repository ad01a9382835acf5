// `handrig serve`'s HTTP/1.1 server (Boost.Beast on Asio): the viewer's files, the model index,
// the models (ETag / If-None-Match, single byte ranges), the live pose stream (Server-Sent
// Events) and a health report. Every client is bounded: connections in all and per address,
// requests per second per address, header bytes, time to send a request, the rate a response
// must be read at, and the number of live streams; a client over a bound is refused or cut off
// without holding up anyone else.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "tools/serve/model_index.h"
#include "tools/serve/pose_hub.h"

namespace handrig::serve {

// A file served from memory (the viewer's, embedded in the binary).
struct StaticFile {
  std::string_view path;          // "/index.html", "/viewer/viewer.js", ...
  std::string_view content_type;  // "text/javascript", ...
  std::span<const unsigned char> data;
};

struct ServerOptions {
  std::string host = "127.0.0.1";                    // address to bind: loopback unless told otherwise
  uint16_t port = 8080;                              // 0: any free port (Server::port() says which)
  int threads = 2;                                   // I/O threads
  size_t max_connections = 1024;                     // open connections in all; more are answered 503
  size_t max_connections_per_client = 128;           // open connections per client address
  size_t max_live_clients = 256;                     // concurrent /live streams; more are answered 503
  double requests_per_second = 200;                  // per client address, sustained (0: unlimited)
  double request_burst = 400;                        // per client address, burst
  uint32_t header_limit = 8192;                      // request line + headers (bytes); more: 431
  std::chrono::milliseconds request_timeout{10000};  // to receive a request's headers once it has started
  std::chrono::milliseconds idle_timeout{15000};     // keep-alive: wait for the next request
  double min_send_bytes_per_second = 64 * 1024;      // a response read slower than this is cut off
  std::chrono::milliseconds live_write_timeout{5000};// a live client that stops reading this long is dropped
  int keepalive_seconds = 15;                        // SSE comment on a quiet stream
  double live_max_rate_hz = 0;                       // cap on /live?rate= (0: none, the source's rate)
  std::string allow_origin;                          // Access-Control-Allow-Origin on the API routes ("": none)
};

struct ServerStats {
  uint64_t connections = 0;           // accepted in all
  uint64_t refused_connections = 0;   // over max_connections / max_connections_per_client
  uint64_t open_connections = 0;      // now
  uint64_t requests = 0;              // parsed requests
  uint64_t status_4xx = 0, status_5xx = 0;
  uint64_t rate_limited = 0;          // 429s
  uint64_t timeouts = 0;              // connections closed for a slow or idle client
  uint64_t bytes_sent = 0;
  uint64_t live_clients = 0;          // now
  uint64_t live_events = 0;           // pose events sent, all clients
  uint64_t live_skipped = 0;          // poses a client was too slow (or rate-limited) to get
  uint64_t live_dropped = 0;          // live clients cut off for not reading
};

class Server {
 public:
  // live: the pose stream, or nullptr (then /live is 404). live_status: extra members for
  // /health's "live" object (the source's statistics); may be empty.
  Server(const ServerOptions& options, ModelIndex& index, PoseHub* live, std::string live_model,
         std::span<const StaticFile> viewer, std::string viewer_missing_reason,
         std::function<nlohmann::json()> live_status = {});
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and starts the I/O threads; throws std::runtime_error saying why it cannot bind.
  void Start();
  uint16_t port() const;
  std::string url() const;  // "http://127.0.0.1:8080/"
  // Closes the listener and every connection and joins the I/O threads (idempotent).
  void Stop();
  ServerStats stats() const;

  struct Impl;  // the listener, the sessions and the counters (http_server.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace handrig::serve
