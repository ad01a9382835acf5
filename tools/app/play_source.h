// Where `handrig play` and `serve --source` get their samples: a CAN source (log replayed in
// real time, cannelloni UDP, SocketCAN), assembled into whole-hand samples (every layout sensor
// of one SYNC), newest wins: a sample that is complete before the previous one was taken
// replaces it and counts as skipped, so no queue of stale poses ever builds up.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "compute/play/pose_solver.h"
#include "io/can/sample_assembler.h"
#include "io/can/transport.h"

namespace handrig::app {

struct HandSample {
  uint64_t sequence = 0;   // unwrapped SYNC counter
  uint16_t counter = 0;    // SYNC counter on the wire
  SensorFrame sensors{};   // readings by sensor id
  uint32_t readings = 0;   // layout sensors with a reading
  int64_t arrival_ns = 0;  // arrival of the frame that completed it (CLOCK_REALTIME)
};

struct PlaySourceStats {
  uint64_t samples = 0;     // whole-hand samples assembled
  uint64_t skipped = 0;     // replaced by a newer one before they could be skinned
  uint64_t stale = 0;       // sensor samples that arrived for an already finished hand sample
  uint64_t incomplete = 0;  // hand samples finished with some layout sensor missing
  uint64_t time_jumps = 0;  // a log's timestamps jumping more than kMaxLogTimeJumpNs (re-anchored)
};

// A log replayed in real time never waits out a gap longer than this, forward or backward
// (a far-future or corrupted timestamp, a clock step): the replay clock is re-anchored so the
// frame after the jump is due at once, and the jump is counted.
constexpr int64_t kMaxLogTimeJumpNs = 1'000'000'000;

class PlaySource {
 public:
  // Opens SOURCE (throws std::runtime_error / std::invalid_argument saying why it cannot).
  PlaySource(const std::string& spec, const SensorLayout& layout);
  // Takes in what has arrived by now, waiting up to wait_ms when nothing is ready. A log's
  // frames arrive at their log time, replayed from now on. False once a finite source is
  // exhausted and its last sample was taken.
  bool Poll(int wait_ms);
  bool ready() const { return has_ready_; }
  // The newest complete sample (ready() must be true).
  HandSample Take();

  const PlaySourceStats& stats() const { return stats_; }
  const io::LinkStats& link() const { return assembler_.stats(); }
  const io::TransportStats& transport() const { return source_->stats(); }
  std::string description() const { return source_->description(); }
  bool live() const { return source_->live(); }

 private:
  void Push(const io::CanFrame& frame);
  void Finish();  // the pending sample becomes the ready one

  std::unique_ptr<io::CanSource> source_;
  io::SampleAssembler assembler_;
  uint32_t layout_mask_ = 0;
  uint32_t layout_count_ = 0;
  std::vector<io::CanFrame> frames_;     // read, not yet pushed (a log's future)
  size_t next_ = 0;
  std::vector<io::SensorSample> samples_;
  bool exhausted_ = false;
  bool clock_set_ = false;
  int64_t log_to_now_ns_ = 0;            // log time + this = replay arrival time
  int64_t last_log_ns_ = 0;              // log time of the last frame pushed
  bool has_pending_ = false, has_ready_ = false;
  HandSample pending_, ready_;
  uint64_t finished_sequence_ = 0;       // newest sequence finished (+1), 0: none
  PlaySourceStats stats_;
};

}  // namespace handrig::app
