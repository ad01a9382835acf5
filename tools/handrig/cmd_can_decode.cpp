// `handrig can-decode`: decoded samples and link statistics from any SOURCE, like candump but
// in sensor terms.
#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "io/can/bus_capacity.h"
#include "io/can/output_file.h"
#include "io/can/sample_assembler.h"
#include "io/can/transport.h"
#include "io/text/utf8.h"
#include "tools/handrig/commands.h"

namespace handrig::cli {
namespace {

volatile std::sig_atomic_t g_decode_stop = 0;
void StopDecode(int) { g_decode_stop = 1; }

struct DecodeArgs {
  std::string source, samples, stats;
  double duration = -1;
  double bitrate = 1e6;
  bool no_print = false;
};

std::string SampleLine(const io::SensorSample& s) {
  char buf[256];
  const int64_t t = s.arrival_ns;
  std::snprintf(buf, sizeof buf,
                "(%010lld.%06lld) S%02d #%05u pos %9.2f %9.2f %9.2f mm  quat %8.5f %8.5f %8.5f %8.5f%s%s%s\n",
                static_cast<long long>(t / 1000000000), static_cast<long long>(t % 1000000000 / 1000), s.sensor,
                s.counter, s.position_mm[0], s.position_mm[1], s.position_mm[2], s.orientation[0], s.orientation[1],
                s.orientation[2], s.orientation[3], s.clamped ? " CLAMPED" : "", s.fault ? " FAULT" : "",
                s.out_of_order ? " OUT-OF-ORDER" : "");
  return buf;
}

std::string SampleJson(const io::SensorSample& s) {
  nlohmann::ordered_json j = {{"sensor", s.sensor},
                              {"counter", s.counter},
                              {"sequence", s.sequence},
                              {"p", {s.position_mm[0], s.position_mm[1], s.position_mm[2]}},
                              {"q", {s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]}},
                              {"clamped", s.clamped},
                              {"fault", s.fault},
                              {"out_of_order", s.out_of_order},
                              {"sync_ns", s.sync_ns},
                              {"first_frame_ns", s.first_frame_ns},
                              {"arrival_ns", s.arrival_ns}};
  return j.dump() + "\n";
}

// SIGINT/SIGTERM end a live capture cleanly: the frames the socket already holds are decoded,
// statistics are still written. No SA_RESTART, so the wait in Receive() returns at once. Installed
// before the source opens (a stop while it opens is one too), restored when it goes.
struct StopOnSignals {
  struct sigaction old_int{}, old_term{};
  StopOnSignals() {
    g_decode_stop = 0;
    struct sigaction stop{};
    stop.sa_handler = StopDecode;
    sigemptyset(&stop.sa_mask);
    sigaction(SIGINT, &stop, &old_int);
    sigaction(SIGTERM, &stop, &old_term);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
};

void RunDecode(const DecodeArgs& a, Globals& globals) {
  auto stop_on_signals = std::make_unique<StopOnSignals>();
  // SocketCAN: a receive buffer for half a second of the fully loaded bus, so a reader that is
  // briefly descheduled loses nothing (the kernel's default holds about 270 frames).
  io::SocketCanOptions can;
  can.receive_buffer_frames = io::MaxFramesIn(0.5, a.bitrate);
  auto source = io::OpenCanSource(a.source, can);
  if (io::ParseEndpoint(a.source).kind == io::EndpointKind::SocketCan &&
      source->stats().receive_buffer_bytes < uint64_t(can.receive_buffer_frames) * 768) {
    spdlog::warn("can-decode: {}: the kernel granted a {} byte receive buffer, about {} frames, not {} (raise "
                 "net.core.rmem_max or run with CAP_NET_ADMIN)",
                 source->description(), source->stats().receive_buffer_bytes,
                 source->stats().receive_buffer_bytes / 768, can.receive_buffer_frames);
  }
  std::unique_ptr<io::OutputFile> samples_out;
  if (!a.samples.empty()) samples_out = std::make_unique<io::OutputFile>(a.samples);
  io::SampleAssembler assembler;
  std::vector<io::CanFrame> frames;
  std::vector<io::SensorSample> samples;


  const bool live = source->live();
  size_t drained = 0;  // frames read after SIGINT/SIGTERM
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(a.duration >= 0 ? a.duration : 1e9));
  int64_t first_ns = -1;
  bool more = true;
  while (more) {
    frames.clear();
    if (g_decode_stop) {
      // Told to stop: decode what the socket already holds (a reader that trails the bus on a
      // loaded machine would otherwise drop its backlog), at most one receive buffer's worth.
      if (!live || drained >= static_cast<size_t>(can.receive_buffer_frames)) break;
      source->Receive(frames, 0);
      if (frames.empty()) break;
      drained += frames.size();
    } else {
      more = source->Receive(frames, 50);
    }
    for (const auto& f : frames) {
      if (!live && a.duration >= 0) {
        if (first_ns < 0) first_ns = f.timestamp_ns;
        if (f.timestamp_ns - first_ns >= static_cast<int64_t>(a.duration * 1e9)) {
          more = false;
          break;
        }
      }
      samples.clear();
      assembler.Push(f, samples);
      for (const auto& s : samples) {
        if (!a.no_print) std::fputs(SampleLine(s).c_str(), stdout);
        if (samples_out) samples_out->Write(SampleJson(s));
      }
    }
    if (live && std::chrono::steady_clock::now() >= deadline) break;
  }
  stop_on_signals.reset();
  assembler.Flush();
  if (samples_out) samples_out->Commit();

  const io::LinkStats& st = assembler.stats();
  const io::TransportStats& ts = source->stats();
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(io::LinkStatsJson(st));
  j["source"] = source->description();
  j["transport"] = {{"frames", ts.frames},
                    {"datagrams", ts.datagrams},
                    {"bad_datagrams", ts.bad_datagrams},
                    {"datagram_sequence_gaps", ts.datagram_sequence_gaps},
                    {"lines", ts.lines},
                    {"bad_lines", ts.bad_lines},
                    {"kernel_drops", ts.kernel_drops},
                    {"receive_buffer_bytes", ts.receive_buffer_bytes},
                    {"last_error", ts.last_error}};
  if (!a.stats.empty()) {
    io::OutputFile out(a.stats);
    // Paths and log text may hold any byte: invalid UTF-8 becomes U+FFFD rather than an exception.
    out.Write(j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
    out.Commit();
  }
  uint64_t total = 0;
  std::string per_sensor;
  for (int s = 0; s < io::kMaxSensors; ++s) {
    if (!(st.sensors_seen & (1u << s))) continue;
    total += st.sensors[s].samples;
    per_sensor += " " + std::to_string(s) + ":" + std::to_string(st.sensors[s].samples);
  }
  std::fflush(stdout);
  std::fprintf(stderr,
               "%s: %llu frames, %llu samples (per sensor%s)\n"
               "  lost %llu, duplicated %llu, reordered %llu, late %llu, malformed %llu, unknown ids %llu, "
               "error frames %llu (bus-off %llu)\n",
               io::TerminalSafe(source->description()).c_str(), (unsigned long long)st.frames, (unsigned long long)total,
               per_sensor.c_str(), (unsigned long long)st.lost, (unsigned long long)st.duplicated,
               (unsigned long long)st.reordered, (unsigned long long)st.late, (unsigned long long)st.malformed,
               (unsigned long long)st.unknown_ids, (unsigned long long)st.error_frames, (unsigned long long)st.bus_off);
  if (ts.kernel_drops) {
    std::fprintf(stderr, "  the kernel dropped %llu frames (receive buffer full)\n", (unsigned long long)ts.kernel_drops);
  }
  if (ts.bad_datagrams || ts.bad_lines) {
    std::fprintf(stderr, "  dropped %llu bad datagrams, %llu bad log lines (last: %s)\n",
                 (unsigned long long)ts.bad_datagrams, (unsigned long long)ts.bad_lines, io::TerminalSafe(ts.last_error).c_str());
  }
  globals.exit_code = 0;
}

}  // namespace

void AddCanDecodeCommand(CLI::App& app, Globals& globals) {
  auto args = std::make_shared<DecodeArgs>();
  auto* cmd = app.add_subcommand("can-decode", "decode sensor samples from a CAN SOURCE and report link statistics");
  cmd->add_option("source", args->source, "SOURCE: candump log file, udp:HOST:PORT (cannelloni) or can:IFACE")
      ->required();
  cmd->add_option("--duration", args->duration,
                  "seconds to run (live source; a log: seconds of log time), default: until the end or SIGINT");
  cmd->add_option("--samples", args->samples, "write every decoded sample (JSON lines)");
  cmd->add_option("--stats", args->stats, "write the link statistics (JSON)");
  cmd->add_flag("--no-print", args->no_print, "do not print the samples");
  cmd->add_option("--bitrate", args->bitrate, "can:IFACE: the bus's bit rate (sizes the socket's receive buffer)")
      ->capture_default_str()->check(CLI::Range(10e3, 1e6));
  cmd->callback([args, &globals] { RunDecode(*args, globals); });
}

}  // namespace handrig::cli
