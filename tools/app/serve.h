// `handrig serve MODELS_DIR`: the personal models to clients over HTTP (index, models with
// ETag and byte ranges), the browser viewer, and, with a source, the live hand pose as
// Server-Sent Events solved by the play session (play_session.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace handrig::app {

struct ServeRequest {
  std::string models_dir, listen = "127.0.0.1:8080", source, model, layout = "default", allow_origin;
  bool calibrate = false;
  double live_rate = 0;        // publishing cap (0: every sample)
  int threads = 2;
  size_t max_connections = 1024, max_per_client = 128, max_live = 256;
  double requests_per_second = 200;
  uint64_t cache_mb = 1024;
  double duration = 0;         // stop after this many seconds (0: until SIGINT/SIGTERM)
};

// Serves until `duration` passes or SIGINT/SIGTERM comes; throws saying why for a bad request
// or a live model or source that cannot be had.
void Serve(const ServeRequest& request);

}  // namespace handrig::app
