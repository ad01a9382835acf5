// util: the atomic writer, the parallel loop and vertex normals every layer shares.
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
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
