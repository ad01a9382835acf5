// `handrig sim`: the sensor-network simulator, writing to any SINK (log file, udp:, can:).
#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <span>
#include <thread>

#include "compute/play/model_pose.h"
#include "compute/sensor_layout.h"
#include "io/gltf/hand_model_glb.h"
#include "io/can/output_file.h"
#include "io/can/transport.h"
#include "tools/handrig/commands.h"
#include "tools/sim/simulator.h"

namespace handrig::cli {
namespace {

volatile std::sig_atomic_t g_sim_stop = 0;
void StopSim(int) { g_sim_stop = 1; }

struct SimArgs {
  std::string to, layout = "default", motion = "mixed", hand = "right", truth, report, model;
  double rate = 240, duration = 2, start_time = -1;
  double bitrate = 1e6, data_bitrate = 5e6;
  bool fd = false, classic = false, fast = false;
  sim::FaultOptions faults;
  std::vector<std::string> dropouts;
};

void RunSim(const SimArgs& a, Globals& globals) {
  sim::SimulatorOptions o;
  if (a.hand != "right" && a.hand != "left") throw std::invalid_argument("--hand must be right or left");
  // The personal model's own skeleton when given (the hand that wears the sensors), else a default hand.
  o.skeleton = a.model.empty() ? DefaultHandSkeleton(a.hand == "left" ? Handedness::Left : Handedness::Right)
                               : SkeletonFromModel(io::ReadHandModelGlb(a.model));
  o.layout = LoadSensorLayout(a.layout, o.skeleton);
  o.motion = a.motion;
  o.rate_hz = a.rate;
  o.duration_s = a.duration;
  o.faults = a.faults;
  for (const auto& d : a.dropouts) o.faults.dropouts.push_back(sim::ParseDropout(d));
  const io::Endpoint endpoint = io::ParseEndpoint(a.to);
  const bool live = endpoint.kind != io::EndpointKind::LogFile;
  const bool bus = endpoint.kind == io::EndpointKind::SocketCan;
  // The chosen bus: SocketCAN says whether the interface is CAN FD (MTU 72); elsewhere classic
  // unless --fd.
  o.fd = a.fd;
  if (bus) {
    const int mtu = io::SocketCanMtu(endpoint.iface);
    if (a.fd && mtu == io::kSocketCanClassicMtu) {
      throw std::invalid_argument(a.to + " is a classic CAN interface (MTU 16): it cannot carry --fd frames");
    }
    if (!a.fd && !a.classic) o.fd = mtu == io::kSocketCanFdMtu;
  }
  o.nominal_bps = a.bitrate;
  o.data_bps = a.data_bitrate;
  if (const JobCheck c = o.Validate(); !c) throw std::invalid_argument(c.why);
  {
    // Refuse what a bus cannot carry; a log or a UDP stream only gets late timestamps.
    const io::BusConfig config = o.Bus();
    const size_t sensors = (o.layout.sensors.empty() ? DefaultSensorLayout(o.skeleton) : o.layout).sensors.size();
    const double load = o.BusLoad();
    char fit[320];
    std::snprintf(fit, sizeof fit,
                  "%zu sensors at %g Hz need %.0f%% of %s (at most %d sensors at this rate, or %.0f Hz for these, "
                  "fit in 70%%)",
                  sensors, o.rate_hz, load * 100, config.name.c_str(),
                  io::MaxSensorsAt(config, o.rate_hz, 0.7, o.sensors_per_node),
                  io::MaxRateFor(config, static_cast<int>(sensors), 0.7, o.sensors_per_node));
    if (load > 1 && bus) {
      throw std::invalid_argument(std::string(fit) + ": the bus cannot carry it; use " +
                                  (o.fd ? "" : "--fd, ") + "a lower --rate or a smaller --layout");
    }
    if (load > 1) {
      spdlog::warn("sim: {}: frame timestamps fall behind the SYNC schedule", fit);
    } else if (load > 0.7) {
      spdlog::warn("sim: {}", fit);
    }
  }
  // Log timestamps start now (or at --start-time); live sinks are paced in real time.
  const int64_t now_us = io::RealtimeNs() / 1000;
  o.start_ns = a.start_time >= 0 ? static_cast<int64_t>(a.start_time * 1e9) : now_us * 1000;
  sim::SensorNetworkSimulator simulator(o);

  io::SocketCanOptions can;
  can.fd = o.fd;
  auto sink = io::OpenCanSink(a.to, can);
  std::unique_ptr<io::OutputFile> truth;
  if (!a.truth.empty()) truth = std::make_unique<io::OutputFile>(a.truth);

  g_sim_stop = 0;
  std::signal(SIGINT, StopSim);
  std::signal(SIGTERM, StopSim);
  spdlog::info("sim: {} sensors ({}), {} Hz, {} s of '{}', {} ({:.1f}% load) -> {}",
               simulator.options().layout.sensors.size(), simulator.options().layout.name, o.rate_hz, o.duration_s,
               o.motion, o.Bus().name, o.BusLoad() * 100, sink->description());
  const auto wall_start = std::chrono::steady_clock::now();
  sim::SimPeriod period;
  auto due = [&](int64_t timestamp_ns) { return wall_start + std::chrono::nanoseconds(timestamp_ns - o.start_ns); };
  while (!g_sim_stop && simulator.Next(period)) {
    if (bus && !a.fast) {
      // Paced to the bit rate: each frame leaves at its bus time, up to 1 ms early (as a CAN
      // controller's transmit queue holds a few frames ahead); what is due goes in one burst.
      // Waking for every frame (a few per 100 us) would cost more than it buys.
      constexpr std::chrono::microseconds kSlack(1000);
      const std::span<const io::CanFrame> frames = period.frames;
      for (size_t i = 0; i < frames.size() && !g_sim_stop;) {
        std::this_thread::sleep_until(due(frames[i].timestamp_ns) - kSlack);
        const auto now = std::chrono::steady_clock::now();
        size_t j = i + 1;
        while (j < frames.size() && due(frames[j].timestamp_ns) <= now + kSlack) ++j;
        sink->Send(frames.subspan(i, j - i));
        i = j;
      }
    } else {
      if (live && !a.fast) std::this_thread::sleep_until(due(period.sync_ns));
      sink->Send(period.frames);
    }
    if (truth) {
      truth->Write(sim::TruthJsonLine(period));
      truth->Write("\n");
    }
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  sink->Close();
  if (truth) truth->Commit();
  const std::string report = sim::InjectedFaultsJson(simulator.injected(), simulator.options());
  if (!a.report.empty()) {
    io::OutputFile out(a.report);
    out.Write(report + "\n");
    out.Commit();
  }
  const auto& x = simulator.injected();
  spdlog::info("sim: {} periods, {} frames sent; injected {} dropped, {} dropout frames, {} duplicated, {} reordered, "
               "{} corrupted{}",
               x.periods, x.frames, x.dropped, x.dropout_frames, x.duplicated, x.reordered, x.corrupted,
               g_sim_stop ? " (interrupted)" : "");
  if (sink->stats().send_failures > 0) {
    spdlog::warn("sim: {} frames could not be sent: {}", sink->stats().send_failures, sink->stats().last_error);
  }
  globals.exit_code = 0;
}

}  // namespace

void AddSimCommand(CLI::App& app, Globals& globals) {
  auto args = std::make_shared<SimArgs>();
  auto* cmd = app.add_subcommand("sim", "simulate the magnetic sensor network on a CAN bus (with fault injection)");
  cmd->add_option("--to", args->to, "SINK: candump log file, udp:HOST:PORT (cannelloni) or can:IFACE")->required();
  cmd->add_option("--layout", args->layout, "sensor layout: default (16), wrist-and-tips (6) or a JSON file")
      ->capture_default_str();
  cmd->add_option("--rate", args->rate, "samples per second per sensor (SYNC rate)")->capture_default_str();
  cmd->add_option("--duration", args->duration, "seconds to simulate")->capture_default_str();
  cmd->add_option("--motion", args->motion, "flex, grasp, pinch, wave or mixed")->capture_default_str();
  cmd->add_option("--hand", args->hand, "right or left")->capture_default_str();
  cmd->add_option("--model", args->model, "simulate this personal model's hand (.glb; its bone lengths and handedness)")
      ->check(CLI::ExistingFile);
  auto* fd = cmd->add_flag("--fd", args->fd, "CAN FD GROUP frames (5 sensors per frame) instead of classic frames "
                                            "(the default on a can: interface that is CAN FD)");
  cmd->add_flag("--classic", args->classic, "classic frames even on a CAN FD interface")->excludes(fd);
  cmd->add_option("--bitrate", args->bitrate, "the bus's (arbitration) bit rate; frames follow at worst-case length")
      ->capture_default_str();
  cmd->add_option("--data-bitrate", args->data_bitrate, "CAN FD data-phase bit rate")->capture_default_str();
  cmd->add_option("--loss", args->faults.loss, "probability that a frame is lost");
  cmd->add_option("--jitter-ms", args->faults.jitter_ms, "each sample period starts up to J ms late");
  cmd->add_option("--reorder", args->faults.reorder, "probability that a frame arrives after the next one of its id");
  cmd->add_option("--duplicate", args->faults.duplicate, "probability that a frame arrives twice");
  cmd->add_option("--corrupt", args->faults.corrupt, "probability that a frame arrives detectably damaged");
  cmd->add_option("--dropout", args->dropouts, "SENSOR:T0-T1: the sensor is silent from T0 to T1 seconds (repeatable)");
  cmd->add_option("--seed", args->faults.seed, "random seed of the fault injection")->capture_default_str();
  cmd->add_option("--truth", args->truth, "write the true sensor poses and joint rotations per sample (JSON lines)");
  cmd->add_option("--report", args->report, "write what was injected and the link statistics to expect (JSON)");
  cmd->add_option("--start-time", args->start_time, "timestamp of the first SYNC in a log (seconds since the epoch)");
  cmd->add_flag("--fast", args->fast, "do not pace a live sink in real time");
  cmd->callback([args, &globals] { RunSim(*args, globals); });
}

}  // namespace handrig::cli
