// PlaySource: frames -> sensor samples -> whole-hand samples, newest wins.
#include "tools/app/play_source.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "io/can/bus_capacity.h"

namespace handrig::app {

namespace {
// SocketCAN: room for half a second of the fully loaded bus, so that a stall's frames wait in the
// socket (and are drained at once) instead of the kernel dropping the newest of them.
io::SocketCanOptions PlayCanOptions() {
  io::SocketCanOptions o;
  o.receive_buffer_frames = io::MaxFramesIn(0.5, 1e6);
  return o;
}
}  // namespace

PlaySource::PlaySource(const std::string& spec, const SensorLayout& layout)
    : source_(io::OpenCanSource(spec, PlayCanOptions())) {
  for (const SensorMount& m : layout.sensors) layout_mask_ |= 1u << m.id;
  layout_count_ = static_cast<uint32_t>(layout.sensors.size());
  frames_.reserve(8192);
  samples_.reserve(64);
}

void PlaySource::Push(const io::CanFrame& frame) {
  samples_.clear();
  assembler_.Push(frame, samples_);
  for (const io::SensorSample& s : samples_) {
    if (!(layout_mask_ & (1u << s.sensor))) continue;
    if (s.sequence + 1 <= finished_sequence_ || s.out_of_order) {
      ++stats_.stale;
      continue;
    }
    if (has_pending_ && s.sequence != pending_.sequence) {
      if (s.sequence < pending_.sequence) {
        ++stats_.stale;
        continue;
      }
      Finish();  // a newer SYNC's sample: the pending one will not complete any more
    }
    if (!has_pending_) {
      pending_ = HandSample{};
      pending_.sequence = s.sequence;
      pending_.counter = s.counter;
      has_pending_ = true;
    }
    SensorReadingPose& r = pending_.sensors[s.sensor];
    if (!r.valid) ++pending_.readings;
    r.valid = true;
    r.pose.translation = glm::dvec3(s.position_mm[0], s.position_mm[1], s.position_mm[2]);
    r.pose.rotation = glm::normalize(glm::dquat(s.orientation[3], s.orientation[0], s.orientation[1], s.orientation[2]));
    pending_.arrival_ns = std::max(pending_.arrival_ns, s.arrival_ns);
    if (pending_.readings == layout_count_) Finish();
  }
}

void PlaySource::Finish() {
  if (!has_pending_) return;
  has_pending_ = false;
  ++stats_.samples;
  if (pending_.readings < layout_count_) ++stats_.incomplete;
  if (has_ready_) ++stats_.skipped;
  ready_ = pending_;
  has_ready_ = true;
  finished_sequence_ = pending_.sequence + 1;
}

bool PlaySource::Poll(int wait_ms) {
  if (source_->live()) {
    // Drain what the socket holds (one Receive reads a bounded batch): after a slow start or a
    // stall the whole backlog goes through the assembler at once and only its newest complete
    // sample is left ready, instead of a queue of old ones skinned one after another.
    int wait = has_ready_ ? 0 : wait_ms;
    for (int batch = 0; batch < 64; ++batch, wait = 0) {
      frames_.clear();
      source_->Receive(frames_, wait);
      if (frames_.empty()) break;
      for (const io::CanFrame& f : frames_) Push(f);
    }
    return true;
  }
  // A log: frames become due at their log time, replayed against the realtime clock.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(has_ready_ ? 0 : wait_ms);
  while (true) {
    if (next_ == frames_.size() && !exhausted_) {
      frames_.clear();
      next_ = 0;
      exhausted_ = !source_->Receive(frames_, 0);
    }
    if (next_ == frames_.size()) {
      if (exhausted_) Finish();  // the last sample is whatever arrived
      return has_ready_;
    }
    io::CanFrame& f = frames_[next_];
    const int64_t now = io::RealtimeNs();
    if (!clock_set_) {
      log_to_now_ns_ = now - f.timestamp_ns;
      last_log_ns_ = f.timestamp_ns;
      clock_set_ = true;
    }
    // Timestamps are int64 ns below 9e18 (candump_log.cpp): the difference cannot overflow.
    if (const int64_t step = f.timestamp_ns - last_log_ns_; step > kMaxLogTimeJumpNs || step < -kMaxLogTimeJumpNs) {
      log_to_now_ns_ = last_log_ns_ + log_to_now_ns_ - f.timestamp_ns;  // due when the frame before it was
      ++stats_.time_jumps;
    }
    last_log_ns_ = f.timestamp_ns;
    const int64_t due = f.timestamp_ns + log_to_now_ns_;
    if (due <= now) {
      f.timestamp_ns = due;  // its arrival, in the live sources' clock
      Push(f);
      ++next_;
      continue;
    }
    if (has_ready_ || std::chrono::steady_clock::now() >= deadline) return true;
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(due - now, 1'000'000)));
  }
}

HandSample PlaySource::Take() {
  has_ready_ = false;
  return ready_;
}

}  // namespace handrig::app
