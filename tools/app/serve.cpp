// `handrig serve MODELS_DIR`: the personal models to clients over HTTP (index, models with
// ETag and byte ranges), the browser viewer, and, with --source, the live hand pose as
// Server-Sent Events solved by the play session (play_session.h), as `handrig play` solves it.
#include "tools/app/serve.h"

#include <pthread.h>
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "compute/play/model_pose.h"
#include "io/can/transport.h"
#include "io/gltf/hand_model_glb.h"
#include "tools/app/play_session.h"
#include "tools/serve/http_server.h"
#include "tools/serve/model_index.h"
#include "tools/serve/pose_hub.h"
#ifdef HANDRIG_HAVE_VIEWER
#include "tools/viewer/viewer_assets.h"
#endif

namespace handrig::app {

namespace {

// "HOST:PORT", "[V6]:PORT", ":PORT" or "PORT".
void ParseListen(const std::string& text, std::string* host, uint16_t* port) {
  std::string h = "127.0.0.1", p = text;
  if (!text.empty() && text[0] == '[') {
    const size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw std::invalid_argument("--listen: expected [IPV6]:PORT, got '" + text + "'");
    h = text.substr(1, close - 1);
    p = text.substr(close + 2);
  } else if (const size_t colon = text.rfind(':'); colon != std::string::npos) {
    if (text.find(':') != colon) throw std::invalid_argument("--listen: write IPv6 addresses as [ADDR]:PORT");
    if (colon > 0) h = text.substr(0, colon);
    p = text.substr(colon + 1);
  }
  if (h == "localhost") h = "127.0.0.1";
  char* end = nullptr;
  const long v = std::strtol(p.c_str(), &end, 10);
  if (p.empty() || *end != '\0' || v < 0 || v > 65535) throw std::invalid_argument("--listen: '" + p + "' is not a port (0-65535; 0 = any free port)");
  *host = h;
  *port = static_cast<uint16_t>(v);
}

bool IsLoopback(const std::string& host) { return host.rfind("127.", 0) == 0 || host == "::1"; }

// One pose as a Server-Sent Event: node-local transforms per joint in skin order.
std::string PoseEvent(uint64_t seq, double t, int64_t sent_ns, uint16_t counter, uint32_t dropouts,
                      std::span<const float> translations, std::span<const float> rotations) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "event: pose\nid: {}\ndata: {{\"seq\":{},\"t\":{:.6f},\"sent_ns\":{},\"sample\":{},\"dropouts\":{},\"translations\":[",
                 seq, seq, t, sent_ns, counter, dropouts);
  for (size_t i = 0; i < translations.size(); ++i) {
    if (i) b.push_back(',');
    fmt::format_to(std::back_inserter(b), "{:.7g}", translations[i]);
  }
  b.append(std::string_view("],\"rotations\":["));
  for (size_t i = 0; i < rotations.size(); ++i) {
    if (i) b.push_back(',');
    fmt::format_to(std::back_inserter(b), "{:.7g}", rotations[i]);
  }
  b.append(std::string_view("]}\n\n"));
  return fmt::to_string(b);
}

// The live session (source -> solver, as `handrig play`'s) -> hub loop, on its own thread.
class LiveProducer {
 public:
  LiveProducer(const ServeRequest& a, const io::HandModel& model, serve::PoseHub& hub)
      : model_(model),
        session_(model, {.source = a.source, .layout = a.layout, .calibrate = a.calibrate, .log_name = "serve"}),
        hub_(hub), min_interval_ns_(a.live_rate > 0 ? static_cast<int64_t>(1e9 / a.live_rate) : 0) {
    nlohmann::ordered_json hello;
    hello["model"] = a.model;
    hello["url"] = "/models/" + a.model + ".glb";
    nlohmann::json names = nlohmann::json::array();
    for (const auto& j : model.joints) names.push_back(j.name);
    hello["joints"] = names;
    hello["layout"] = session_.layout().name;
    hello["source"] = session_.source().description();
    hello["rate_hz"] = a.live_rate > 0 ? nlohmann::json(a.live_rate) : nlohmann::json(nullptr);
    hello["format"] = "per joint in `joints` order: glTF node-local translation (metres, x y z) and rotation (x y z w)";
    hub_.SetHello("event: hello\ndata: " + hello.dump() + "\n\n");
  }

  void Start() { thread_ = std::thread([this] { Run(); }); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::string description() const { return session_.source().description(); }

  nlohmann::json Status() const {
    return {{"source", session_.source().description()}, {"layout", session_.layout().name},
            {"samples", session_.taken()}, {"solved", session_.solved()}, {"calibrated", session_.calibrated()}};
  }

 private:
  void Run() {
    std::vector<float> translations(3 * model_.joints.size()), rotations(4 * model_.joints.size());
    int64_t first_ns = -1, last_publish_ns = 0;
    uint64_t seq = 0;
    SessionPose solved;
    try {
      while (!stop_) {
        const PlaySession::Step step = session_.Next(20, &solved);
        if (step == PlaySession::Step::Ended) {
          const std::string source = session_.source().description();
          hub_.End("the source " + source + " has ended");
          spdlog::info("serve: live source {} ended after {} samples", source, session_.taken());
          return;
        }
        if (step == PlaySession::Step::Idle) continue;
        const HandSample& sample = solved.sample;
        const SolvedPose& pose = solved.pose;
        const int64_t now = io::RealtimeNs();
        if (min_interval_ns_ && last_publish_ns && now - last_publish_ns < min_interval_ns_) continue;
        last_publish_ns = now;
        NodeLocalTransforms(model_, pose.root, pose.joints, translations, rotations);
        if (first_ns < 0) first_ns = sample.arrival_ns;
        auto live = std::make_shared<serve::LivePose>();
        live->seq = ++seq;
        live->sent_ns = now;
        live->event = PoseEvent(seq, (sample.arrival_ns - first_ns) * 1e-9, now, sample.counter, pose.dropouts,
                                translations, rotations);
        hub_.Publish(std::move(live));
      }
    } catch (const std::exception& e) {
      spdlog::error("serve: live source failed: {}", e.what());
      hub_.End(std::string("the live source failed: ") + e.what());
    }
  }

  const io::HandModel& model_;
  PlaySession session_;
  serve::PoseHub& hub_;
  int64_t min_interval_ns_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

void Serve(const ServeRequest& a) {
  serve::ServerOptions opt;
  ParseListen(a.listen, &opt.host, &opt.port);
  if (a.threads < 1 || a.threads > 64) throw std::invalid_argument("--threads must be 1..64");
  if (a.live_rate < 0 || a.live_rate > 10000) throw std::invalid_argument("--live-rate must be 0..10000 poses per second");
  if (a.requests_per_second < 0) throw std::invalid_argument("--max-request-rate must be >= 0 (0: unlimited)");
  if (a.max_connections < 1 || a.max_per_client < 1 || a.max_live < 1)
    throw std::invalid_argument("--max-connections, --max-connections-per-client and --max-live-clients must be >= 1");
  if (!a.model.empty() && a.source.empty()) throw std::invalid_argument("--model needs --source (the live stream drives that model)");
  if (!a.source.empty() && a.model.empty()) throw std::invalid_argument("--source needs --model NAME (the model the live stream drives)");
  opt.threads = a.threads;
  opt.max_connections = a.max_connections;
  opt.max_connections_per_client = a.max_per_client;
  opt.max_live_clients = a.max_live;
  opt.requests_per_second = a.requests_per_second;
  opt.request_burst = std::max(50.0, 2 * a.requests_per_second);
  opt.allow_origin = a.allow_origin;

  serve::IndexLimits limits;
  limits.cache_bytes = a.cache_mb << 20;
  serve::ModelIndex index(a.models_dir, limits);
  const auto snap = index.Snapshot(true);
  size_t models = 0, takes = 0;
  for (const auto& e : snap->entries) {
    models += e.kind == "model";
    takes += e.kind == "take";
  }
  for (const auto& [path, why] : snap->skipped) spdlog::warn("serve: not serving {}: {}", path, why);

  // The live stream: the named model's skeleton, solved from the source's samples.
  std::unique_ptr<serve::PoseHub> hub;
  std::unique_ptr<io::HandModel> live_model;
  std::unique_ptr<LiveProducer> producer;
  std::string model_name = a.model;
  if (model_name.size() > 4 && model_name.compare(model_name.size() - 4, 4, ".glb") == 0) model_name.resize(model_name.size() - 4);
  if (!a.source.empty()) {
    const serve::ModelEntry* entry = snap->Find(model_name);
    if (!entry) throw std::invalid_argument("--model " + a.model + ": no such model in " + a.models_dir + " (see GET /models)");
    live_model = std::make_unique<io::HandModel>(io::ReadHandModelGlb(entry->path.string()));
    hub = std::make_unique<serve::PoseHub>();
    ServeRequest named = a;
    named.model = model_name;
    producer = std::make_unique<LiveProducer>(named, *live_model, *hub);
  }

  std::vector<serve::StaticFile> viewer;
  std::string viewer_missing = "this build has no viewer (tools/viewer was not configured)";
#ifdef HANDRIG_HAVE_VIEWER
  for (const auto& f : handrig::viewer::ViewerAssets()) viewer.push_back({f.path, f.content_type, f.data});
  viewer_missing = std::string(handrig::viewer::ViewerMissingReason());
#endif
  if (viewer.empty()) spdlog::warn("serve: {}", viewer_missing);

  // Signals are taken by sigwait on this thread: block them before any other thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  LiveProducer* p = producer.get();
  serve::Server server(opt, index, hub.get(), model_name, viewer, viewer_missing,
                       p ? std::function<nlohmann::json()>([p] { return p->Status(); }) : std::function<nlohmann::json()>());
  server.Start();
  if (!IsLoopback(opt.host))
    spdlog::warn("serve: listening on {} — every host that can reach it can download the models and the live pose", opt.host);
  if (producer) producer->Start();
  const std::string take_count = takes ? fmt::format(" and {} take{}", takes, takes == 1 ? "" : "s") : "";
  std::printf("serving %zu model%s%s from %s at %s%s\n", models, models == 1 ? "" : "s", take_count.c_str(), index.root().c_str(),
              server.url().c_str(),
              producer ? (" (live: " + model_name + " from " + producer->description() + ")").c_str() : "");
  std::fflush(stdout);

  if (a.duration > 0) {
    timespec wait{static_cast<time_t>(a.duration), static_cast<long>((a.duration - std::floor(a.duration)) * 1e9)};
    siginfo_t info;
    sigtimedwait(&signals, &info, &wait);
  } else {
    int sig = 0;
    sigwait(&signals, &sig);
  }
  spdlog::info("serve: stopping");
  if (producer) producer->Stop();
  server.Stop();
  pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);
  const serve::ServerStats st = server.stats();
  spdlog::info("serve: {} connections ({} refused), {} requests ({} 4xx, {} 5xx, {} rate-limited, {} timeouts), "
               "{:.1f} MB sent, {} live events",
               st.connections, st.refused_connections, st.requests, st.status_4xx, st.status_5xx, st.rate_limited,
               st.timeouts, st.bytes_sent / 1e6, st.live_events);
}

}  // namespace handrig::app
