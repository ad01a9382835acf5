// `handrig serve MODELS_DIR`: the personal models to clients over HTTP (index, models with
// ETag and byte ranges), the browser viewer, and, with --source, the live hand pose as
// Server-Sent Events solved by the play session (play_session.h), as `handrig play` solves it.
// The options; the work is tools/app/serve.cpp.
#include "tools/app/serve.h"
#include "tools/handrig/commands.h"

namespace handrig::cli {

void AddServeCommand(CLI::App& app, Globals& globals) {
  auto a = std::make_shared<app::ServeRequest>();
  auto* cmd = app.add_subcommand("serve", "serve the models, the browser viewer and the live pose over HTTP");
  cmd->add_option("MODELS_DIR", a->models_dir, "folder of .glb models (subfolders included)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--listen", a->listen, "HOST:PORT to bind ([V6]:PORT for IPv6; port 0 = any free one)")->capture_default_str();
  cmd->add_option("--source", a->source, "live SOURCE: candump log file (replayed in real time), udp:HOST:PORT or can:IFACE");
  cmd->add_option("--model", a->model, "the model (NAME in GET /models) the live source drives");
  cmd->add_option("--layout", a->layout, "sensor layout: default (16), wrist-and-tips (6) or a JSON file")->capture_default_str();
  cmd->add_flag("--calibrate", a->calibrate, "take the first complete sample as the reference (scan) pose");
  cmd->add_option("--live-rate", a->live_rate, "publish at most this many poses per second (0: every sample; clients may ask for less with /live?rate=HZ)")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "I/O threads")->capture_default_str();
  cmd->add_option("--max-connections", a->max_connections, "open connections in all")->capture_default_str();
  cmd->add_option("--max-connections-per-client", a->max_per_client, "open connections per client address")->capture_default_str();
  cmd->add_option("--max-live-clients", a->max_live, "concurrent /live streams")->capture_default_str();
  cmd->add_option("--max-request-rate", a->requests_per_second, "requests per second per client address (0: unlimited)")
      ->capture_default_str();
  cmd->add_option("--cache-mb", a->cache_mb, "model bytes kept in memory")->capture_default_str();
  cmd->add_option("--allow-origin", a->allow_origin, "send Access-Control-Allow-Origin: ORIGIN (e.g. '*') for browser clients on other origins");
  cmd->add_option("--duration", a->duration, "stop after this many seconds (0: until Ctrl-C / SIGTERM)");
  cmd->callback([a, &globals] {
    app::Serve(*a);
    globals.exit_code = 0;
  });
}


}  // namespace handrig::cli
