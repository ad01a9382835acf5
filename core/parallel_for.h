// The project's one parallel loop (fork-join over one pool of worker threads for the whole
// process: no thread is started per call). A range's exception never reaches std::terminate: the
// loop finishes or stops, waits for every range, and rethrows it on the caller's thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace handrig {

// Threads to use when the caller passes 0: the machine's hardware concurrency (at least 1).
// No cap: a loop that stops scaling earlier says so with min_per_range or its own count.
inline unsigned ResolveThreads(unsigned threads) {
  if (threads) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw ? hw : 1;
}

// How many ranges ParallelFor splits `count` items into: at most `threads` (0: ResolveThreads),
// each range holding about min_per_range items or more, at least 1. Size per-range results by it.
inline unsigned ParallelRangeCount(size_t count, unsigned threads, size_t min_per_range = 1) {
  const size_t by_size = count / std::max<size_t>(min_per_range, 1);
  return static_cast<unsigned>(std::clamp<size_t>(by_size, 1, ResolveThreads(threads)));
}

namespace detail {
// Runs call(ctx, i) for i in [0, n), i = 0 on the calling thread and the others on the process's
// worker pool (core/parallel_for.cpp); returns when all have finished. While it waits, the caller
// runs queued ranges itself (its own or another loop's), so a loop nested in a range, or loops
// started from several threads at once, never wait for a thread that is not coming. Each range
// catches its own exception; the caller rethrows the lowest range's.
void RunRanges(unsigned n, void (*call)(void*, unsigned), void* ctx);

// Workers in the pool: the hardware's concurrency less one (the caller is the other), started on
// first use and kept for the process's life.
unsigned PoolWorkers();

template <class Work>
void RunOnThreads(unsigned n, Work& work) {
  if (n <= 1) {
    work(0u);
    return;
  }
  RunRanges(n, [](void* w, unsigned i) { (*static_cast<Work*>(w))(i); }, &work);
}
}  // namespace detail

// fn(begin, end, range_index) once per range: [0, count) in ParallelRangeCount contiguous ranges
// of ceil(count / ranges) items (the last ones shorter, possibly empty), range 0 on the calling
// thread. The ranges depend only on the arguments, so per-range partial results (sums, first
// problems) combine the same way on every run. Returns the number of ranges.
template <class Fn>
unsigned ParallelFor(size_t count, unsigned threads, Fn&& fn, size_t min_per_range = 1) {
  const unsigned ranges = ParallelRangeCount(count, threads, min_per_range);
  const size_t chunk = (count + ranges - 1) / ranges;
  auto work = [&](unsigned r) {
    const size_t b = std::min(count, r * chunk), e = std::min(count, b + chunk);
    fn(b, e, r);
  };
  detail::RunOnThreads(ranges, work);
  return ranges;
}

// fn(item, thread_index) for every item in [0, count), items handed out one at a time from a
// shared counter: for items of very uneven cost. Results must be written by item (which thread
// runs an item varies). After an exception no further items are started.
template <class Fn>
void ParallelForEach(size_t count, unsigned threads, Fn&& fn) {
  const unsigned n = static_cast<unsigned>(std::clamp<size_t>(ResolveThreads(threads), 1, std::max<size_t>(count, 1)));
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  auto work = [&](unsigned t) {
    try {
      for (size_t i; !failed.load(std::memory_order_relaxed) && (i = next.fetch_add(1, std::memory_order_relaxed)) < count;)
        fn(i, t);
    } catch (...) {
      failed = true;
      throw;
    }
  };
  detail::RunOnThreads(n, work);
}

}  // namespace handrig
