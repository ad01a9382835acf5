#include "tools/serve/pose_hub.h"

#include <vector>

namespace handrig::serve {

void PoseHub::SetHello(std::string event) {
  std::lock_guard lock(mutex_);
  hello_ = std::move(event);
}

std::string PoseHub::hello() const {
  std::lock_guard lock(mutex_);
  return hello_;
}

void PoseHub::Publish(std::shared_ptr<const LivePose> pose) {
  {
    std::lock_guard lock(mutex_);
    latest_ = std::move(pose);
  }
  published_.fetch_add(1);
  Notify();
}

void PoseHub::End(std::string reason) {
  {
    std::lock_guard lock(mutex_);
    end_reason_ = std::move(reason);
  }
  ended_.store(true);
  Notify();
}

std::shared_ptr<const LivePose> PoseHub::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::string PoseHub::end_reason() const {
  std::lock_guard lock(mutex_);
  return end_reason_;
}

uint64_t PoseHub::Subscribe(Listener listener) {
  std::lock_guard lock(mutex_);
  const uint64_t id = next_id_++;
  listeners_[id] = std::move(listener);
  return id;
}

void PoseHub::Unsubscribe(uint64_t id) {
  std::lock_guard lock(mutex_);
  listeners_.erase(id);
}

size_t PoseHub::subscribers() const {
  std::lock_guard lock(mutex_);
  return listeners_.size();
}

void PoseHub::Notify() {
  // Copy under the lock, call outside it: a listener may (un)subscribe.
  std::vector<Listener> calls;
  {
    std::lock_guard lock(mutex_);
    calls.reserve(listeners_.size());
    for (auto& [id, l] : listeners_) calls.push_back(l);
  }
  for (auto& l : calls) l();
}

}  // namespace handrig::serve
