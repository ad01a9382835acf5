// util: the atomic writer, the parallel loop and vertex normals every layer shares.
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/parallel_for.h"
#include "core/vertex_normals.h"

namespace fs = std::filesystem;
using namespace handrig;

namespace {

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("handrig-util-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

size_t Entries(const fs::path& dir) { return std::distance(fs::directory_iterator(dir), fs::directory_iterator()); }

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(AtomicFile, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path dir = TempDir("write");
  const std::string path = (dir / "out.txt").string();
  util::WriteFileAtomically(path, std::string_view("old"));
  {
    util::AtomicFile file(path);
    file.Write("new ");
    const std::string big(3 << 20, 'x');  // past the buffer: written straight through
    file.Write(big);
    EXPECT_EQ(Read(path), "old") << "nothing replaced before Commit";
    EXPECT_EQ(Entries(dir), 2u) << "the temporary sits beside the target";
    file.Commit();
  }
  EXPECT_EQ(Read(path).size(), 4u + (3u << 20));
  EXPECT_EQ(Read(path).substr(0, 4), "new ");
  EXPECT_EQ(Entries(dir), 1u);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  fs::remove_all(dir);
}

TEST(AtomicFile, AnAbandonedWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path dir = TempDir("abandon");
  const std::string path = (dir / "out.bin").string();
  util::WriteFileAtomically(path, std::string_view("kept"));
  try {
    util::AtomicFile file(path);
    file.Write("half of a file");
    throw std::runtime_error("the producer failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(Read(path), "kept");
  EXPECT_EQ(Entries(dir), 1u);
  fs::remove_all(dir);
}

TEST(AtomicFile, FailuresNameThePathAndTheReason) {
  const fs::path dir = TempDir("fail");
  const std::string missing = (dir / "no-such-folder" / "out.txt").string();
  try {
    util::WriteFileAtomically(missing, std::string_view("x"));
    ADD_FAILURE() << "expected AtomicWriteError";
  } catch (const util::AtomicWriteError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(missing), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
  EXPECT_THROW(util::AtomicFile((dir / "").string()), util::AtomicWriteError);  // a folder, not a file
  // A folder where the file should go: the rename fails, nothing is left behind.
  fs::create_directories(dir / "taken");
  EXPECT_THROW(util::WriteFileAtomically((dir / "taken").string(), std::string_view("x")), util::AtomicWriteError);
  EXPECT_TRUE(fs::is_directory(dir / "taken"));
  EXPECT_EQ(Entries(dir), 1u);
  util::AtomicFile once((dir / "once").string());
  once.Commit();
  EXPECT_THROW(once.Write("late"), util::AtomicWriteError);
  fs::remove_all(dir);
}

TEST(ParallelFor, CoversEveryItemOnceInDeterministicRanges) {
  for (size_t count : {size_t{0}, size_t{1}, size_t{7}, size_t{1000}}) {
    std::vector<std::atomic<int>> seen(count);
    std::vector<std::pair<size_t, size_t>> ranges(8, {0, 0});
    const unsigned used = ParallelFor(count, 4, [&](size_t b, size_t e, unsigned r) {
      ranges[r] = {b, e};
      for (size_t i = b; i < e; ++i) ++seen[i];
    });
    EXPECT_LE(used, 4u);
    EXPECT_EQ(used, ParallelRangeCount(count, 4));
    for (size_t i = 0; i < count; ++i) EXPECT_EQ(seen[i], 1) << "item " << i << " of " << count;
    for (unsigned r = 1; r < used; ++r) EXPECT_EQ(ranges[r].first, std::min(count, ranges[r - 1].second));
  }
  EXPECT_EQ(ParallelRangeCount(100, 8, 50), 2u) << "min_per_range limits the ranges";
  EXPECT_EQ(ParallelRangeCount(10, 8, 50), 1u);
  EXPECT_GE(ResolveThreads(0), 1u);
}

TEST(ParallelFor, AWorkersExceptionReachesTheCaller) {
  std::atomic<int> finished{0};
  try {
    ParallelFor(100, 4, [&](size_t b, size_t, unsigned r) {
      if (r == 2) throw std::runtime_error("range at " + std::to_string(b));
      ++finished;
    });
    ADD_FAILURE() << "expected the worker's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "range at 50");
  }
  EXPECT_EQ(finished, 3) << "the other ranges ran to their end and were joined";
  EXPECT_THROW(ParallelForEach(1000, 3,
                               [&](size_t i, unsigned) {
                                 if (i == 17) throw std::out_of_range("item 17");
                               }),
               std::out_of_range);
}

// The loops share one pool of workers started once: once every worker has run a range, no range
// runs on a thread that is new (a thread_local flag is fresh on every new thread, as on the
// threads a per-call fork-join would start). The warm-up runs until each of the pool's threads
// and the caller has taken a range: a fixed count of loops was not enough under a sanitizer on a
// loaded machine, where the caller took every range of 20 loops before the one worker woke.
TEST(ParallelFor, RunsOnThePoolsThreadsNotOnNewOnes) {
  thread_local bool seen_before = false;
  std::atomic<int> fresh{0};
  auto mark = [&](size_t, size_t, unsigned) {
    if (!seen_before) ++fresh;
    seen_before = true;
  };
  ParallelFor(64, 8, mark);  // starts the pool
  const int threads = static_cast<int>(detail::PoolWorkers()) + 1;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (fresh < threads && std::chrono::steady_clock::now() < give_up) {
    ParallelFor(64, 8, mark);
  }
  ASSERT_EQ(fresh, threads) << "every pool thread and the caller ran a range within 20 s";
  fresh = 0;
  for (int i = 0; i < 200; ++i) ParallelFor(64, 8, mark);
  EXPECT_EQ(fresh, 0) << "ranges ran on threads started after the pool";
  const unsigned hw = std::thread::hardware_concurrency();
  EXPECT_EQ(detail::PoolWorkers(), hw > 1 ? hw - 1 : 0u);
}

// A loop inside a loop's range, and loops started from several threads at once, finish: a caller
// waiting for its ranges runs queued ones itself.
TEST(ParallelFor, NestedAndConcurrentLoopsFinish) {
  std::vector<std::atomic<int>> seen(8 * 8 * 50);
  ParallelFor(8, 8, [&](size_t b, size_t e, unsigned) {
    for (size_t o = b; o < e; ++o) {
      ParallelFor(8, 8, [&](size_t ib, size_t ie, unsigned) {
        for (size_t i = ib; i < ie; ++i) {
          for (size_t k = 0; k < 50; ++k) ++seen[(o * 8 + i) * 50 + k];
        }
      });
    }
  });
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << i;
  std::atomic<long> total{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c) {
    callers.emplace_back([&] {
      for (int rep = 0; rep < 100; ++rep) {
        ParallelFor(100, 4, [&](size_t b, size_t e, unsigned) { total += static_cast<long>(e - b); });
      }
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total, 4 * 100 * 100);
}

TEST(ParallelForEach, HandsOutEveryItemOnce) {
  std::vector<std::atomic<int>> seen(5000);
  std::atomic<unsigned> max_thread{0};
  ParallelForEach(seen.size(), 3, [&](size_t i, unsigned t) {
    ++seen[i];
    unsigned m = max_thread;
    while (t > m && !max_thread.compare_exchange_weak(m, t)) {
    }
  });
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << i;
  EXPECT_LT(max_thread, 3u);
}

TEST(VertexNormals, AreaWeightedUnitAndTheFallbackForAVertexInNoTriangle) {
  // Two triangles folded along x: the shared edge's vertices average them by area; vertex 4 is
  // in no triangle, vertex 5 only in a degenerate one.
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2, 5, 5, 5, 7, 7, 7};
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 3, 1, 5, 5, 0};
  std::vector<float> n(positions.size());
  ComputeVertexNormals(positions, indices, n);
  EXPECT_FLOAT_EQ(n[2 * 3 + 2], 1.0f);  // vertex 2: only the z = 0 triangle, normal +Z
  EXPECT_FLOAT_EQ(n[3 * 3 + 1], 1.0f);  // vertex 3: only the x-z triangle (area 1), normal +Y
  // Vertex 0: (0, 0, 0.5) + (0, 1, 0) (twice the areas), normalised.
  EXPECT_NEAR(n[1], 1.0 / std::sqrt(1.25), 1e-6);
  EXPECT_NEAR(n[2], 0.5 / std::sqrt(1.25), 1e-6);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(n[4 * 3 + k], 0.0f) << "no triangle: the default fallback (0, 0, 0)";
  for (int k = 0; k < 3; ++k) EXPECT_EQ(n[5 * 3 + k], 0.0f) << "degenerate only: no normal either";
  ComputeVertexNormals(positions, indices, n, {0.0f, 0.0f, 1.0f});
  EXPECT_EQ(n[4 * 3 + 2], 1.0f);
  EXPECT_EQ(n[5 * 3 + 2], 1.0f);
  EXPECT_NEAR(n[1], 1.0 / std::sqrt(1.25), 1e-6) << "the fallback changes nothing else";
}

}  // namespace
