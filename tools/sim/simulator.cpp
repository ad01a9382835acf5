// The sensor-network simulator.
#include "tools/sim/simulator.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/can/bus_capacity.h"

namespace handrig::sim {
namespace {

constexpr int64_t kSilenceNs = 100'000'000;  // AssemblerOptions::silence_ns default

double ParseNumber(std::string_view s, std::string_view spec) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) {
    throw std::invalid_argument("--dropout '" + std::string(spec) + "': expected SENSOR:T0-T1 (e.g. 3:0.5-1.25)");
  }
  return v;
}

io::SensorReading Reading(const SensorTruth& s) {
  io::SensorReading r;
  r.sensor = static_cast<uint8_t>(s.id);
  for (int i = 0; i < 3; ++i) r.position_mm[i] = static_cast<float>(s.pose.translation[i]);
  const glm::dquat& q = s.pose.rotation;
  r.orientation = {float(q.x), float(q.y), float(q.z), float(q.w)};
  return r;
}

}  // namespace

Dropout ParseDropout(std::string_view spec) {
  const size_t colon = spec.find(':');
  const size_t dash = spec.find('-', colon == std::string_view::npos ? 0 : colon + 2);
  if (colon == std::string_view::npos || dash == std::string_view::npos) {
    throw std::invalid_argument("--dropout '" + std::string(spec) + "': expected SENSOR:T0-T1 (e.g. 3:0.5-1.25)");
  }
  Dropout d;
  const double sensor = ParseNumber(spec.substr(0, colon), spec);
  d.t0_s = ParseNumber(spec.substr(colon + 1, dash - colon - 1), spec);
  d.t1_s = ParseNumber(spec.substr(dash + 1), spec);
  if (sensor != std::floor(sensor) || sensor < 0 || sensor >= io::kMaxSensors) {
    throw std::invalid_argument("--dropout '" + std::string(spec) + "': sensor must be 0..31");
  }
  d.sensor = static_cast<int>(sensor);
  if (!(d.t1_s > d.t0_s) || d.t0_s < 0) {
    throw std::invalid_argument("--dropout '" + std::string(spec) + "': needs 0 <= T0 < T1");
  }
  return d;
}

JobCheck SimulatorOptions::Validate() const {
  if (!(rate_hz >= 1 && rate_hz <= 10000)) return JobCheck{"--rate must be 1..10000 Hz"};
  if (!(duration_s > 0 && duration_s * rate_hz <= 1e8)) return JobCheck{"--duration must be > 0 (and < 1e8 samples)"};
  if (sensors_per_node < 1 || sensors_per_node > io::kGroupMaxSlots) return JobCheck{"sensors per node must be 1..5"};
  const auto& f = faults;
  for (double p : {f.loss, f.duplicate, f.reorder, f.corrupt}) {
    if (!(p >= 0 && p <= 1)) return JobCheck{"fault probabilities must be 0..1"};
  }
  if (!(f.loss + f.duplicate + f.reorder + f.corrupt <= 1)) {
    return JobCheck{"--loss + --duplicate + --reorder + --corrupt must not exceed 1"};
  }
  if (!(f.jitter_ms >= 0 && f.jitter_ms <= 1000)) return JobCheck{"--jitter-ms must be 0..1000"};
  std::set<int> ids;
  for (const auto& s : layout.sensors) ids.insert(s.id);
  for (const auto& d : f.dropouts) {
    if (!ids.count(d.sensor)) {
      return JobCheck{"--dropout: sensor " + std::to_string(d.sensor) + " is not in layout '" + layout.name + "'"};
    }
  }
  if (fd && layout.sensors.size() > size_t(io::kMaxSensorNodes) * sensors_per_node) {
    return JobCheck{"too many sensors for 32 nodes"};
  }
  // ISO 11898: up to 1 Mbit/s in arbitration; CAN FD data phases run up to about 12 Mbit/s.
  if (!(nominal_bps >= 10e3 && nominal_bps <= 1e6)) return JobCheck{"--bitrate must be 10000..1000000 bit/s"};
  if (fd && !(data_bps >= nominal_bps && data_bps <= 12e6)) {
    return JobCheck{"--data-bitrate must be --bitrate..12000000 bit/s"};
  }
  return {};
}

io::BusConfig SimulatorOptions::Bus() const {
  char name[96];
  if (fd) {
    std::snprintf(name, sizeof name, "CAN FD %g/%g Mbit/s", nominal_bps / 1e6, data_bps / 1e6);
  } else {
    if (nominal_bps >= 1e6) {
      std::snprintf(name, sizeof name, "classic CAN %g Mbit/s", nominal_bps / 1e6);
    } else {
      std::snprintf(name, sizeof name, "classic CAN %g kbit/s", nominal_bps / 1e3);
    }
  }
  return {name, fd, nominal_bps, fd ? data_bps : nominal_bps};
}

double SimulatorOptions::BusLoad() const {
  const size_t sensors = layout.sensors.empty() ? DefaultSensorLayout(skeleton).sensors.size() : layout.sensors.size();
  return io::BusLoad(Bus(), static_cast<int>(sensors), rate_hz, sensors_per_node);
}

SensorNetworkSimulator::SensorNetworkSimulator(SimulatorOptions options)
    : options_(std::move(options)), rng_(options_.faults.seed) {
  if (options_.layout.sensors.empty()) options_.layout = DefaultSensorLayout(options_.skeleton);
  if (const JobCheck c = options_.Validate(); !c) throw std::invalid_argument(c.why);
  EvaluateMotion(options_.motion, 0.0);  // rejects an unknown motion now
  periods_ = static_cast<uint64_t>(std::llround(options_.duration_s * options_.rate_hz));
  if (periods_ < 1) periods_ = 1;
  injected_.periods = periods_;
  // Expected silences: each dropout leaves a gap of (silent periods + 1) sample periods.
  for (const auto& d : options_.faults.dropouts) {
    uint64_t silent = 0;
    for (uint64_t i = 0; i < periods_; ++i) silent += InDropout(d.sensor, i) && i / options_.rate_hz >= d.t0_s &&
                                                      i / options_.rate_hz < d.t1_s;
    if (silent > 0 && (silent + 1) * 1e9 / options_.rate_hz >= kSilenceNs) ++injected_.silences[d.sensor];
  }
}

bool SensorNetworkSimulator::InDropout(int sensor, uint64_t index) const {
  if (index == 0 || index + 1 >= periods_) return false;  // first and last periods are always intact
  const double t = index / options_.rate_hz;
  for (const auto& d : options_.faults.dropouts) {
    if (d.sensor == sensor && t >= d.t0_s && t < d.t1_s) return true;
  }
  return false;
}

int64_t SensorNetworkSimulator::BusTimeNs(const io::CanFrame& f) const {
  // Frames follow each other as on a loaded bus at the configured bit rates, worst-case lengths.
  const auto& o = options_;
  if (!f.fd()) return std::llround(io::ClassicFrameBits(std::min<int>(f.len, 8), false) * 1e9 / o.nominal_bps);
  const auto bits = io::CanFdFrameBits(io::CanFdRoundUpLen(f.len), false);
  return std::llround(bits.nominal * 1e9 / o.nominal_bps + bits.data * 1e9 / o.data_bps);
}

void SensorNetworkSimulator::Corrupt(io::CanFrame& f) {
  const io::DecodedFrame d = io::DecodeFrame(f);
  enum Mode { kTruncate, kReserved, kOutOfRange };
  std::vector<Mode> modes = {kTruncate};
  if (d.kind == io::FrameKind::Group) modes.push_back(kReserved);
  if (d.kind == io::FrameKind::Position || d.kind == io::FrameKind::Orientation ||
      (d.kind == io::FrameKind::Group && d.value_count > 0)) {
    modes.push_back(kOutOfRange);
  }
  const Mode mode = modes[rng_() % modes.size()];
  io::DecodeProblem problem = io::DecodeProblem::WrongLength;
  switch (mode) {
    case kTruncate: {
      int len = f.len - 1;
      if (d.kind == io::FrameKind::Group) {
        const int used = io::kGroupHeaderLen + io::kGroupSlotLen * d.value_count;
        len = 0;
        for (uint8_t l : io::kCanFdDlcToLen) {
          if (l < used) len = l;
        }
      } else if (d.kind != io::FrameKind::Sync) {
        len = static_cast<int>(rng_() % 8);
      }
      for (int b = len; b < io::kCanFdMaxLen; ++b) f.data[b] = 0;
      f.len = static_cast<uint8_t>(len);
      break;
    }
    case kReserved:
      f.data[2] |= 0x10;
      problem = io::DecodeProblem::ReservedBits;
      break;
    case kOutOfRange: {
      std::span<uint8_t> bytes(f.data.data(), f.len);
      if (d.kind == io::FrameKind::Position) {
        io::PutBits(bytes, 16, 16, 0x8000);  // x = -32768
      } else if (d.kind == io::FrameKind::Orientation) {
        for (int k = 0; k < 3; ++k) io::PutBits(bytes, 19 + 15 * k, 15, 0x3FFF);  // no unit quaternion
      } else {
        io::PutBits(bytes.subspan(io::kGroupHeaderLen), 7, 16, 0x8000);
      }
      problem = io::DecodeProblem::OutOfRange;
      break;
    }
  }
  ++injected_.corrupted_by_problem[std::string(io::DecodeProblemName(problem))];
}

bool SensorNetworkSimulator::Next(SimPeriod& p) {
  if (index_ >= periods_) return false;
  const auto& o = options_;
  p = SimPeriod{};
  p.index = index_;
  p.counter = static_cast<uint16_t>(index_);
  p.t_s = index_ / o.rate_hz;
  p.state = EvaluateMotion(o.motion, p.t_s);
  AnglesToLocalRotations(p.state.angles, o.skeleton.hand, p.local_rotations);
  ForwardKinematicsJob fk;
  fk.skeleton = &o.skeleton;
  fk.root = p.state.root;
  fk.local_rotations = p.local_rotations;
  fk.joints = p.joints;
  fk.Run();
  std::vector<RigidTransform> poses(o.layout.sensors.size());
  SensorPoses(o.layout, p.joints, poses);
  for (size_t i = 0; i < poses.size(); ++i) {
    const int id = o.layout.sensors[i].id;
    p.sensors.push_back({id, poses[i], !InDropout(id, index_)});
  }

  // The clean frames of this period, and which sensors each one carries.
  struct Planned {
    io::CanFrame frame;
    std::vector<int> sensors;
  };
  std::vector<Planned> planned;
  planned.push_back({io::EncodeSync(p.counter), {}});
  if (o.fd) {
    for (size_t first = 0, node = 0; first < p.sensors.size(); first += o.sensors_per_node, ++node) {
      std::vector<io::SensorReading> readings;
      std::vector<int> ids;
      for (size_t i = first; i < std::min(p.sensors.size(), first + o.sensors_per_node); ++i) {
        if (!p.sensors[i].sent) continue;
        readings.push_back(Reading(p.sensors[i]));
        ids.push_back(p.sensors[i].id);
      }
      planned.push_back({io::EncodeGroupFrame(static_cast<uint8_t>(node), p.counter, readings), ids});
    }
  } else {
    for (const auto& s : p.sensors) {
      if (s.sent) planned.push_back({io::EncodePositionFrame(p.counter, Reading(s)), {s.id}});
    }
    for (const auto& s : p.sensors) {
      if (s.sent) {
        planned.push_back({io::EncodeOrientationFrame(p.counter, Reading(s)), {s.id}});
      } else {
        injected_.dropout_frames += 2;
      }
    }
  }

  // Faults, at most one per frame; none in the first and last period.
  const bool protect = index_ == 0 || index_ + 1 >= periods_;
  const auto& f = o.faults;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::array<bool, io::kMaxSensors> intact{};
  for (const auto& s : p.sensors) intact[s.id] = s.sent;
  std::vector<io::CanFrame> out;
  for (Planned& pl : planned) {
    io::CanFrame& frame = pl.frame;
    const auto waiting = held_.find(frame.id);
    const bool must_be_normal = protect || waiting != held_.end();
    const double r = must_be_normal ? 1.0 : uniform(rng_);
    // A frame may be held back only if its identifier sends again next period.
    bool next_present = index_ + 1 < periods_;
    for (int id : pl.sensors) {
      if (!o.fd && InDropout(id, index_ + 1)) next_present = false;
    }
    if (r < f.loss) {
      ++injected_.dropped;
      for (int id : pl.sensors) intact[id] = false;
    } else if (r < f.loss + f.duplicate) {
      ++injected_.duplicated;
      out.push_back(frame);
      out.push_back(frame);
    } else if (r < f.loss + f.duplicate + f.reorder && next_present) {
      ++injected_.reordered;
      held_[frame.id] = frame;
    } else if (r < f.loss + f.duplicate + f.reorder + f.corrupt) {
      ++injected_.corrupted;
      Corrupt(frame);
      for (int id : pl.sensors) intact[id] = false;
      out.push_back(frame);
    } else {
      out.push_back(frame);
    }
    if (waiting != held_.end()) {
      out.push_back(waiting->second);
      held_.erase(waiting);
    }
  }
  for (const auto& s : p.sensors) {
    if (intact[s.id]) {
      ++injected_.samples[s.id];
    } else {
      ++injected_.missing[s.id];
    }
  }

  // Timestamps: the SYNC at its (jittered) instant, every frame after the previous one's bus time.
  const int64_t nominal = o.start_ns + static_cast<int64_t>(std::llround(index_ * 1e9 / o.rate_hz));
  const int64_t jitter = f.jitter_ms > 0 ? static_cast<int64_t>(uniform(rng_) * f.jitter_ms * 1e6) : 0;
  int64_t t = std::max(nominal + jitter, last_end_ns_);
  p.sync_ns = t;
  for (io::CanFrame& frame : out) {
    frame.timestamp_ns = t;
    t += BusTimeNs(frame);
    const io::DecodedFrame d = io::DecodeFrame(frame);
    ++injected_.frames;
    if (d.problem == io::DecodeProblem::None) {
      if (d.kind == io::FrameKind::Sync) ++injected_.sync_frames;
      if (d.kind == io::FrameKind::Position || d.kind == io::FrameKind::Orientation ||
          d.kind == io::FrameKind::Group) {
        ++injected_.data_frames;
      }
    }
  }
  last_end_ns_ = t;
  p.frames = std::move(out);
  ++index_;
  return true;
}

std::string InjectedFaultsJson(const InjectedFaults& x, const SimulatorOptions& o) {
  nlohmann::ordered_json j;
  j["layout"] = o.layout.name;
  j["motion"] = o.motion;
  j["rate_hz"] = o.rate_hz;
  j["fd"] = o.fd;
  j["bus"] = o.Bus().name;
  j["bus_load"] = o.BusLoad();
  j["seed"] = o.faults.seed;
  j["periods"] = x.periods;
  j["injected"] = {{"dropped", x.dropped},       {"dropout_frames", x.dropout_frames},
                   {"duplicated", x.duplicated}, {"reordered", x.reordered},
                   {"corrupted", x.corrupted}};
  nlohmann::ordered_json expect;
  expect["frames"] = x.frames;
  expect["sync_frames"] = x.sync_frames;
  expect["data_frames"] = x.data_frames;
  expect["lost"] = x.lost();
  expect["duplicated"] = x.duplicated;
  expect["reordered"] = x.reordered;
  expect["late"] = 0;
  expect["malformed"] = x.corrupted;
  expect["malformed_by_problem"] = x.corrupted_by_problem;
  expect["unknown_ids"] = 0;
  nlohmann::ordered_json sensors = nlohmann::ordered_json::object();
  uint64_t samples = 0;
  for (const auto& s : o.layout.sensors) {
    samples += x.samples[s.id];
    sensors[std::to_string(s.id)] = {
        {"samples", x.samples[s.id]}, {"missing", x.missing[s.id]}, {"silences", x.silences[s.id]}};
  }
  expect["samples"] = samples;
  expect["sensors"] = sensors;
  j["expected_stats"] = expect;
  return j.dump(2);
}

std::string TruthJsonLine(const SimPeriod& p) {
  auto vec = [](const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  auto quat = [](const glm::dquat& q) { return nlohmann::json::array({q.x, q.y, q.z, q.w}); };
  nlohmann::ordered_json j;
  j["index"] = p.index;
  j["counter"] = p.counter;
  j["t"] = p.t_s;
  j["sync_ns"] = p.sync_ns;
  j["root"] = {{"p", vec(p.state.root.translation)}, {"q", quat(p.state.root.rotation)}};
  nlohmann::ordered_json sensors = nlohmann::ordered_json::array();
  for (const auto& s : p.sensors) {
    sensors.push_back({{"id", s.id}, {"p", vec(s.pose.translation)}, {"q", quat(s.pose.rotation)}, {"sent", s.sent}});
  }
  j["sensors"] = sensors;
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (int i = 0; i < kJointCount; ++i) {
    joints.push_back({{"name", std::string(kJointNames[i])},
                      {"q", quat(p.local_rotations[i])},
                      {"flexion_deg", p.state.angles[i].flexion_deg},
                      {"abduction_deg", p.state.angles[i].abduction_deg}});
  }
  j["joints"] = joints;
  return j.dump();
}

}  // namespace handrig::sim
