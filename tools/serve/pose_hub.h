// One live hand pose, fanned out to every `/live` subscriber: the producer (the sensor source +
// pose solver) publishes each pose once, already formatted as a Server-Sent Event, and each
// subscriber sends the newest one it has not sent (a slow client skips poses; nothing queues).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace handrig::serve {

struct LivePose {
  uint64_t seq = 0;       // 1, 2, ... in publishing order
  int64_t sent_ns = 0;    // CLOCK_REALTIME when published (for end-to-end latency)
  std::string event;      // "event: pose\nid: ...\ndata: {...}\n\n"
};

class PoseHub {
 public:
  using Listener = std::function<void()>;  // must be cheap and non-blocking (it runs on the producer's thread)

  // The stream's first event for every subscriber ("event: hello ..."), set before serving.
  void SetHello(std::string event);
  std::string hello() const;

  void Publish(std::shared_ptr<const LivePose> pose);
  // The source is exhausted (a log that ended) or failed: subscribers get `event: end`.
  void End(std::string reason);

  std::shared_ptr<const LivePose> latest() const;
  bool ended() const { return ended_.load(); }
  std::string end_reason() const;
  uint64_t published() const { return published_.load(); }

  uint64_t Subscribe(Listener listener);
  void Unsubscribe(uint64_t id);
  size_t subscribers() const;

 private:
  void Notify();
  mutable std::mutex mutex_;
  std::string hello_, end_reason_;
  std::shared_ptr<const LivePose> latest_;
  std::map<uint64_t, Listener> listeners_;
  uint64_t next_id_ = 1;
  std::atomic<bool> ended_{false};
  std::atomic<uint64_t> published_{0};
};

}  // namespace handrig::serve
