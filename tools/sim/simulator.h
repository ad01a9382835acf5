// A sensor network on a CAN bus, simulated: hand motion -> joint transforms -> sensor poses ->
// protocol frames, one SYNC period at a time, with exactly accounted fault injection.
//
// Faults are drawn per frame (at most one each) and never in the first and last period, so a
// receiver can observe every one of them: a loss before a stream's first frame or after its
// last cannot be seen by anyone. A reordered frame is held back until right after the next
// frame of the same identifier; a corrupted frame is damaged in a way the protocol detects
// (truncated, reserved bits set, or an impossible value code).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "compute/hand_kinematics.h"
#include "core/job_check.h"
#include "compute/sensor_layout.h"
#include "io/can/bus_capacity.h"
#include "io/can/can_frame.h"
#include "io/can/sensor_protocol.h"
#include "tools/sim/hand_motion.h"

namespace handrig::sim {

struct Dropout {
  int sensor = 0;    // sensor id
  double t0_s = 0;   // silent from t0 ...
  double t1_s = 0;   // ... to t1 (exclusive), seconds from the start
};
// "SENSOR:T0-T1", e.g. "3:0.5-1.25"; throws std::invalid_argument.
Dropout ParseDropout(std::string_view spec);

struct FaultOptions {
  double loss = 0;        // probability that a frame is dropped
  double duplicate = 0;   // ... is sent twice in a row
  double reorder = 0;     // ... is held back past the next frame of its identifier
  double corrupt = 0;     // ... arrives detectably damaged
  double jitter_ms = 0;   // each SYNC period starts 0..J ms late (frames keep their order)
  std::vector<Dropout> dropouts;  // sensors that go silent for a while
  uint64_t seed = 1;      // the random draws are a function of the seed alone
};

struct SimulatorOptions {
  HandSkeleton skeleton = DefaultHandSkeleton();
  SensorLayout layout;                // sensors and where they ride (empty: the default layout)
  std::string motion = "mixed";       // MotionNames()
  double rate_hz = 240;               // SYNC (sample) rate
  double duration_s = 2;              // simulated time
  bool fd = false;                    // CAN FD GROUP frames instead of classic POSITION + ORIENTATION
  int sensors_per_node = 5;           // FD: sensors per node (GROUP frame), 1..5
  double nominal_bps = 1e6;           // the bus: arbitration bit rate (classic: the bit rate) ...
  double data_bps = 5e6;              // ... and the CAN FD data bit rate; frames follow at worst-case length
  int64_t start_ns = 0;               // timestamp of the first SYNC (ns since the epoch)
  FaultOptions faults;
  JobCheck Validate() const;          // whether the simulator can run these, else what is wrong
  io::BusConfig Bus() const;          // the bus these options describe
  // Fraction of the bus the layout's fault-free traffic uses (io::BusLoad; > 1: it does not fit).
  double BusLoad() const;
};

struct SensorTruth {
  int id = 0;                // sensor id
  RigidTransform pose;       // true pose in the transmitter frame (mm)
  bool sent = true;          // false while the sensor is in a dropout
};

// One SYNC period.
struct SimPeriod {
  uint64_t index = 0;                 // 0, 1, 2, ...
  uint16_t counter = 0;               // SYNC counter (index mod 65536)
  double t_s = 0;                     // simulated time of the SYNC
  int64_t sync_ns = 0;                // timestamp of the SYNC frame (jitter included)
  std::vector<io::CanFrame> frames;   // what goes on the wire now, in order, faults applied, timestamped
  HandMotionState state;              // the motion at t
  std::array<glm::dquat, kJointCount> local_rotations{};  // joint rotations relative to the rest frames
  std::array<RigidTransform, kJointCount> joints{};       // world (transmitter-frame) joint transforms
  std::vector<SensorTruth> sensors;   // every layout sensor's true pose
};

// What the simulator did, in the receiver's terms: a correct receiver's link statistics equal these.
struct InjectedFaults {
  uint64_t periods = 0;
  uint64_t frames = 0;               // frames put on the wire (duplicates and damaged ones included)
  uint64_t sync_frames = 0;          // intact SYNC frames on the wire (duplicates included)
  uint64_t data_frames = 0;          // intact sample frames on the wire (duplicates included)
  uint64_t dropped = 0;              // frames the loss fault removed
  uint64_t dropout_frames = 0;       // frames never sent because a sensor was silent (classic)
  uint64_t duplicated = 0;
  uint64_t reordered = 0;
  uint64_t corrupted = 0;
  std::map<std::string, uint64_t> corrupted_by_problem;  // io::DecodeProblemName -> frames
  std::array<uint64_t, io::kMaxSensors> samples{};       // complete samples a receiver can assemble
  std::array<uint64_t, io::kMaxSensors> missing{};       // sample periods it cannot
  std::array<uint64_t, io::kMaxSensors> silences{};      // dropouts of at least 100 ms
  uint64_t lost() const { return dropped + dropout_frames + corrupted; }  // gaps in identifier sequences
};

class SensorNetworkSimulator {
 public:
  explicit SensorNetworkSimulator(SimulatorOptions options);
  uint64_t period_count() const { return periods_; }
  // Fills the next period; false after the last one.
  bool Next(SimPeriod& period);
  const InjectedFaults& injected() const { return injected_; }
  const SimulatorOptions& options() const { return options_; }

 private:
  bool InDropout(int sensor, uint64_t index) const;
  void Corrupt(io::CanFrame& frame);
  int64_t BusTimeNs(const io::CanFrame& frame) const;

  SimulatorOptions options_;
  uint64_t periods_ = 0;
  uint64_t index_ = 0;
  int64_t last_end_ns_ = 0;
  std::mt19937_64 rng_;
  std::map<uint32_t, io::CanFrame> held_;  // reordered frames waiting for their identifier's next frame
  InjectedFaults injected_;
};

// The report (sim --report) and the truth line (sim --truth, one per period) as JSON.
std::string InjectedFaultsJson(const InjectedFaults& faults, const SimulatorOptions& options);
std::string TruthJsonLine(const SimPeriod& period);

}  // namespace handrig::sim
