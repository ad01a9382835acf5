#include "core/parallel_for.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace handrig::detail {
namespace {

// One loop's ranges: what to call, how many are not finished, each range's exception.
struct Group {
  void (*call)(void*, unsigned);
  void* ctx;
  unsigned pending;                       // ranges not finished (guarded by the pool's mutex)
  std::vector<std::exception_ptr> errors;  // per range
};

struct Task {
  Group* group;
  unsigned index;
};

// A FIFO of ranges and the threads that run them. Leaked on purpose: it lives as long as the
// process, and its threads (detached) may still wait on it while static objects are destroyed.
class Pool {
 public:
  Pool() {
    const unsigned hw = std::thread::hardware_concurrency();
    const unsigned want = hw > 1 ? hw - 1 : 0;
    for (unsigned i = 0; i < want; ++i) {
      try {
        std::thread([this] { Work(); }).detach();
        ++workers_;
      } catch (...) {  // no more threads: callers run the rest themselves
        break;
      }
    }
  }

  unsigned workers() const { return workers_; }

  void Run(unsigned n, void (*call)(void*, unsigned), void* ctx) {
    Group g{call, ctx, n, std::vector<std::exception_ptr>(n)};
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (unsigned i = 1; i < n; ++i) queue_.push_back({&g, i});
    }
    if (n > 2) tasks_.notify_all(); else tasks_.notify_one();
    RunOne({&g, 0});
    // Help until this loop's ranges are done: take any queued range, else wait for ours.
    std::unique_lock<std::mutex> lock(mutex_);
    while (g.pending > 0) {
      if (!queue_.empty()) {
        const Task t = queue_.front();
        queue_.pop_front();
        lock.unlock();
        RunOne(t);
        lock.lock();
      } else {
        done_.wait(lock);
      }
    }
    lock.unlock();
    for (const std::exception_ptr& e : g.errors) {
      if (e) std::rethrow_exception(e);
    }
  }

 private:
  void RunOne(const Task& t) {
    try {
      t.group->call(t.group->ctx, t.index);
    } catch (...) {
      t.group->errors[t.index] = std::current_exception();
    }
    bool last;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last = --t.group->pending == 0;
    }
    // Waiters of other loops wake too and wait again: a wake per loop, not per range of work.
    if (last) done_.notify_all();
  }

  void Work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      tasks_.wait(lock, [this] { return !queue_.empty(); });
      const Task t = queue_.front();
      queue_.pop_front();
      lock.unlock();
      RunOne(t);
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable tasks_;  // a range was queued
  std::condition_variable done_;   // a loop's last range finished
  std::deque<Task> queue_;
  unsigned workers_ = 0;
};

Pool& ThePool() {
  static Pool* pool = new Pool();
  return *pool;
}

}  // namespace

void RunRanges(unsigned n, void (*call)(void*, unsigned), void* ctx) { ThePool().Run(n, call, ctx); }

unsigned PoolWorkers() { return ThePool().workers(); }

}  // namespace handrig::detail
