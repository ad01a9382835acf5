// One live session: samples from a source (play_source.h) solved for a personal model's
// skeleton, the sensor mounts calibrated on the first complete sample when asked. Shared by
// `handrig play` (skins, renders and records what it solves) and `handrig serve --source`
// (publishes it), so both take samples, calibrate and solve by one rule.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "compute/play/model_pose.h"
#include "compute/play/pose_solver.h"
#include "core/hand_model.h"
#include "tools/app/play_source.h"

namespace handrig::app {

struct PlaySessionOptions {
  std::string source;              // SOURCE: candump log (replayed in real time), udp:HOST:PORT or can:IFACE
  std::string layout = "default";  // default (16), wrist-and-tips (6) or a JSON file
  bool calibrate = false;          // the first complete sample is the reference (scan) pose
  std::string log_name = "play";   // what its log lines start with ("play", "serve")
};

// A sample and its solved pose.
struct SessionPose {
  HandSample sample;
  SolvedPose pose;
  std::chrono::steady_clock::time_point solve_start;  // just before the solver ran
};

class PlaySession {
 public:
  enum class Step { Solved, Idle, Ended };

  // Reads the skeleton from the model, loads the layout and opens the source; throws saying why
  // one cannot be had. The model must outlive the session.
  PlaySession(const io::HandModel& model, const PlaySessionOptions& options);

  // Waits up to wait_ms for the source. Solved: *out holds the newest sample, solved. Idle:
  // nothing to solve yet (no sample, or still waiting for a complete one to calibrate on).
  // Ended: a finite source is exhausted.
  Step Next(int wait_ms, SessionPose* out);

  const io::HandModel& model() const { return model_; }
  const HandSkeleton& skeleton() const { return skeleton_; }
  const SensorLayout& layout() const { return layout_; }
  const PlaySource& source() const { return source_; }
  // These three may be read from another thread while Next runs.
  bool calibrated() const { return calibrated_; }
  uint64_t taken() const { return taken_; }    // samples taken from the source
  uint64_t solved() const { return solved_; }  // of them solved (all but those before the reference)

 private:
  const io::HandModel& model_;
  HandSkeleton skeleton_;
  SensorLayout layout_;
  PoseSolver solver_;
  PlaySource source_;
  bool calibrate_;
  std::string log_name_;
  std::atomic<bool> calibrated_{false};
  std::atomic<uint64_t> taken_{0}, solved_{0};
};

}  // namespace handrig::app
