#include "compute/mesh_pieces.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <numeric>
#include <string>

#include "core/parallel_for.h"

namespace handrig {

JobCheck MeshPiecesJob::Validate() const {
  if (!keep) return {"keep: no output"};
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + " is not a multiple of 3"};
  if (vertex_count >= UINT32_MAX) return {"vertex_count: " + std::to_string(vertex_count) + " does not fit 32-bit indices"};
  if (!(keep_fraction >= 0.0 && keep_fraction <= 1.0)) return {"keep_fraction: outside 0..1"};
  if (!positions.empty() && positions.size() != 3 * vertex_count) {
    return {"positions: " + std::to_string(positions.size()) + " floats for " + std::to_string(vertex_count) + " vertices"};
  }
  if (!(flat_share >= 0.0 && flat_share <= 1.0)) return {"flat_share: outside 0..1"};
  return CheckTriangleIndices(indices, vertex_count);
}

namespace {

// A concurrent union-find over vertex ids (Anderson and Woll's scheme): a root is linked under
// the smaller of the two roots by a compare-and-swap, so every parent id is at most its child's,
// and a path is halved by plain stores of an ancestor (still one after any concurrent link).
// The pieces come out the same whatever the threads' interleaving.
uint32_t Root(uint32_t* parent, uint32_t v) {
  for (;;) {
    const uint32_t p = std::atomic_ref<uint32_t>(parent[v]).load(std::memory_order_relaxed);
    if (p == v) return v;
    const uint32_t g = std::atomic_ref<uint32_t>(parent[p]).load(std::memory_order_relaxed);
    if (g != p) std::atomic_ref<uint32_t>(parent[v]).store(g, std::memory_order_relaxed);
    v = g;
  }
}

void Join(uint32_t* parent, uint32_t a, uint32_t b) {
  for (;;) {
    a = Root(parent, a);
    b = Root(parent, b);
    if (a == b) return;
    if (a > b) std::swap(a, b);
    uint32_t expected = b;  // b is a root unless the other thread linked it meanwhile
    if (std::atomic_ref<uint32_t>(parent[b]).compare_exchange_strong(expected, a, std::memory_order_relaxed)) return;
  }
}

}  // namespace

void MeshPiecesJob::Run(unsigned threads) const {
  const size_t n = vertex_count;
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  const size_t triangles = indices.size() / 3;
  ParallelFor(triangles, threads, [&](size_t begin, size_t end, unsigned) {
    uint32_t* p = parent.data();
    for (size_t t = begin; t < end; ++t) {
      const uint32_t* tri = indices.data() + 3 * t;
      Join(p, tri[0], tri[1]);
      Join(p, tri[0], tri[2]);
    }
  }, 1u << 16);
  // Every parent id is at most its child's (the smaller root wins, halving only lowers it), so
  // one pass in increasing order replaces each id by its piece's label: a root takes the next
  // label, any other vertex its parent's, which the pass has already relabelled.
  std::vector<uint32_t> size;
  for (size_t v = 0; v < n; ++v) {
    if (parent[v] == v) {
      parent[v] = static_cast<uint32_t>(size.size());
      size.push_back(0);
    } else {
      parent[v] = parent[parent[v]];
    }
    ++size[parent[v]];
  }
  // A piece of one vertex is a vertex in no triangle (or in degenerate ones alone).
  const uint32_t largest = size.empty() ? 0 : *std::max_element(size.begin(), size.end());
  const double floor = std::max(2.0, keep_fraction * largest);
  size_t count = 0, dropped = 0, loose = 0;
  for (const uint32_t s : size) {
    if (s == 1) {
      ++loose;
      continue;
    }
    ++count;
    if (s < floor) ++dropped;
  }
  // Flat pieces beside the largest: only when there are any to look at (a scan of one piece
  // pays nothing). Second moments per piece, then its smallest and largest principal spreads.
  std::vector<uint8_t> flat(size.size(), 0);
  size_t flat_count = 0;
  const size_t kept_pieces = count - dropped;
  if (!positions.empty() && kept_pieces > 1) {
    struct Moments {
      double n = 0, s[3] = {}, ss[6] = {};
    };
    std::vector<Moments> m(size.size());
    for (size_t v = 0; v < n; ++v) {
      if (size[parent[v]] < floor) continue;
      Moments& p = m[parent[v]];
      const double x[3] = {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
      p.n += 1;
      for (int i = 0, k = 0; i < 3; ++i) {
        p.s[i] += x[i];
        for (int j = i; j < 3; ++j) p.ss[k++] += x[i] * x[j];
      }
    }
    // Eigenvalues of a symmetric 3x3 (trigonometric form): the variances along the principal axes.
    auto spreads = [](const Moments& p, double* lo, double* hi) {
      double c[6];
      for (int i = 0, k = 0; i < 3; ++i) {
        for (int j = i; j < 3; ++j, ++k) c[k] = p.ss[k] / p.n - (p.s[i] / p.n) * (p.s[j] / p.n);
      }
      const double a = c[0], b = c[3], d = c[5], e = c[1], f = c[2], g = c[4];  // xx yy zz xy xz yz
      const double q = (a + b + d) / 3, p1 = e * e + f * f + g * g;
      const double p2 = (a - q) * (a - q) + (b - q) * (b - q) + (d - q) * (d - q) + 2 * p1;
      const double pp = std::sqrt(p2 / 6);
      if (pp < 1e-30) {
        *lo = *hi = q;
        return;
      }
      const double B[6] = {(a - q) / pp, e / pp, f / pp, (b - q) / pp, g / pp, (d - q) / pp};  // xx xy xz yy yz zz
      const double det = B[0] * (B[3] * B[5] - B[4] * B[4]) - B[1] * (B[1] * B[5] - B[4] * B[2]) + B[2] * (B[1] * B[4] - B[3] * B[2]);
      const double phi = std::acos(std::clamp(det / 2, -1.0, 1.0)) / 3;
      *hi = q + 2 * pp * std::cos(phi);
      *lo = q + 2 * pp * std::cos(phi + 2.0943951023931953);
    };
    const size_t big = static_cast<size_t>(std::max_element(size.begin(), size.end()) - size.begin());
    double big_lo = 0, big_hi = 0;
    spreads(m[big], &big_lo, &big_hi);
    const double thin = flat_share * std::sqrt(std::max(0.0, big_hi));
    for (size_t k = 0; k < size.size(); ++k) {
      if (k == big || size[k] < floor || m[k].n < 3) continue;
      double lo = 0, hi = 0;
      spreads(m[k], &lo, &hi);
      if (std::sqrt(std::max(0.0, lo)) < thin) {
        flat[k] = 1;
        ++flat_count;
      }
    }
  }
  keep->resize(n);
  size_t dropped_v = 0;
  for (size_t v = 0; v < n; ++v) {
    const uint32_t k0 = parent[v];
    const bool k = size[k0] >= floor && !flat[k0];
    (*keep)[v] = k;
    dropped_v += !k;
  }
  dropped += flat_count;
  if (pieces) *pieces = count;
  if (dropped_pieces) *dropped_pieces = dropped;
  if (flat_pieces) *flat_pieces = flat_count;
  if (dropped_vertices) *dropped_vertices = dropped_v;
  if (loose_vertices) *loose_vertices = loose;
}

}  // namespace handrig
