#include "compute/rig/simplify.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>

#include <meshoptimizer.h>

#include "compute/rig/rig_error.h"
#include "core/vertex_normals.h"

namespace handrig {

namespace {
void CheckSkinnedMesh(const io::ModelMesh& full) {
  const size_t n = full.vertex_count();
  if (full.positions.size() % 3 != 0 || full.normals.size() != full.positions.size() || full.indices.size() % 3 != 0 ||
      full.joints.size() != 4 * n || full.weights.size() != 4 * n) {
    throw RigError("simplify: the mesh's positions, normals, joints and weights do not match its " + std::to_string(n) +
                   " vertices");
  }
}
}  // namespace

SimplifiedTriangles SimplifyTriangles(std::span<const float> positions, std::span<const uint32_t> indices,
                                      size_t target_vertices, const SimplifyOptions& options) {
  const size_t n = positions.size() / 3;
  if (positions.size() % 3 != 0 || indices.size() % 3 != 0) {
    throw RigError("simplify: positions or indices are not whole vertices and triangles");
  }
  for (uint32_t i : indices) {
    if (i >= n) throw RigError("simplify: an index refers to vertex " + std::to_string(i) + " of " + std::to_string(n));
  }
  if (target_vertices < 4) throw RigError("simplify: target of " + std::to_string(target_vertices) + " vertices is below 4");
  const auto t0 = std::chrono::steady_clock::now();
  SimplifiedTriangles rep;
  if (target_vertices >= n) {
    rep.all = true;
    return rep;
  }
  const size_t triangle_count = indices.size() / 3;

  // A large mesh is first thinned by vertex clustering (meshopt_simplifySloppy: one pass, little
  // memory) to twice the target's triangles, its vertices compacted, then simplified as below: a
  // fraction of the time and memory of meshopt_simplify on the whole (which keeps ~100 bytes per
  // vertex of the input, and whose time follows its input). The clusters are a few tenths of a
  // millimetre on a hand scan, under the playback copy's edge length, and the collapses that
  // follow choose among the kept vertices (bench_simplify: twice is as close to the full surface
  // as four times, in half the collapse time).
  std::vector<uint32_t> base_indices;     // what meshopt_simplify starts from (empty: the full mesh's)
  std::vector<float> base_positions;      // its vertices (compacted; empty: the full mesh's)
  std::vector<uint32_t> base_to_full;     // base vertex -> full vertex
  double sloppy_error = 0.0;
  const size_t target_triangles = target_vertices * 2;
  const size_t multiple_triangles = static_cast<size_t>(options.sloppy_multiple * static_cast<double>(target_triangles));
  if (triangle_count > options.sloppy_above_triangles && triangle_count > multiple_triangles) {
    const size_t keep = std::max(options.sloppy_min_triangles, multiple_triangles);
    base_indices.resize(indices.size());
    float e = 0.0f;
    const size_t kept = meshopt_simplifySloppy(base_indices.data(), indices.data(), indices.size(),
                                               positions.data(), n, 3 * sizeof(float), 3 * keep, 1.0f, &e);
    base_indices.resize(kept);
    std::vector<uint32_t> remap(n);
    const size_t m = meshopt_optimizeVertexFetchRemap(remap.data(), base_indices.data(), base_indices.size(), n);
    if (m >= 3 && m < n) {
      meshopt_remapIndexBuffer(base_indices.data(), base_indices.data(), base_indices.size(), remap.data());
      base_positions.resize(3 * m);
      base_to_full.resize(m);
      for (size_t v = 0; v < n; ++v) {
        if (remap[v] == ~0u) continue;
        base_to_full[remap[v]] = static_cast<uint32_t>(v);
        std::copy_n(&positions[3 * v], 3, &base_positions[3 * size_t{remap[v]}]);
      }
      sloppy_error = e;
      rep.sloppy_triangles = base_indices.size() / 3;
    } else {
      base_indices.clear();
    }
    rep.sloppy_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  const std::span<const uint32_t> in_indices = base_indices.empty() ? indices : std::span<const uint32_t>(base_indices);
  const std::span<const float> in_positions = base_positions.empty() ? positions : std::span<const float>(base_positions);
  const size_t in_n = in_positions.size() / 3;

  // A closed surface has about two triangles per vertex: aim there, 2 % up (meshopt_simplify's
  // last round of collapses lands up to 5 % under the triangle target after the pre-pass). A miss is corrected on the
  // result itself (its vertices compacted: a fraction of the input), which costs a fraction of
  // the first run; only too few vertices (a clustered or open mesh has more triangles per
  // vertex) need a run on the input again, aiming higher.
  std::vector<uint32_t> out(in_indices.size());
  size_t target_indices = std::min(in_indices.size(), static_cast<size_t>(6.0 * 1.02 * static_cast<double>(target_vertices)) / 3 * 3);
  size_t count = 0;
  double error = 0.0;
  std::vector<uint32_t> remap(in_n), sub_to_in, sub_out;
  std::vector<float> sub_positions;
  const auto used_vertices = [&] {
    // optimizeVertexFetchRemap numbers the used vertices in first-use order: the count, and the
    // compaction a trim needs.
    return meshopt_optimizeVertexFetchRemap(remap.data(), out.data(), count, in_n);
  };
  const auto timed = [&](auto&& run) {
    const auto p0 = std::chrono::steady_clock::now();
    run();
    rep.pass_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - p0).count());
  };
  // target_error 1 (the whole extent): the vertex count decides, not an error bound.
  timed([&] {
    float e = 0.0f;
    count = meshopt_simplify(out.data(), in_indices.data(), in_indices.size(), in_positions.data(), in_n,
                             3 * sizeof(float), target_indices, 1.0f, 0, &e);
    error = e;
  });
  for (int pass = 1;; ++pass) {
    const size_t used = used_vertices();
    rep.passes = pass;
    const double ratio = static_cast<double>(used) / static_cast<double>(target_vertices);
    const bool too_few = ratio < 0.95 && target_indices < in_indices.size();
    if ((ratio <= 1.02 && !too_few) || count <= 3 || pass == 3) break;
    if (too_few) {
      target_indices = std::min(in_indices.size(),
                                static_cast<size_t>(std::floor(static_cast<double>(target_indices) / ratio)) / 3 * 3);
      timed([&] {
        float e = 0.0f;
        count = meshopt_simplify(out.data(), in_indices.data(), in_indices.size(), in_positions.data(), in_n,
                                 3 * sizeof(float), target_indices, 1.0f, 0, &e);
        error = e;
      });
      continue;
    }
    // Too many: trim the result, its vertices compacted. The errors of the two runs add up (a bound).
    const size_t before = count;
    timed([&] {
      sub_to_in.resize(used);
      sub_positions.resize(3 * used);
      for (size_t v = 0; v < in_n; ++v) {
        if (remap[v] == ~0u) continue;
        sub_to_in[remap[v]] = static_cast<uint32_t>(v);
        std::copy_n(&in_positions[3 * v], 3, &sub_positions[3 * size_t{remap[v]}]);
      }
      std::vector<uint32_t> sub_in(count);
      meshopt_remapIndexBuffer(sub_in.data(), out.data(), count, remap.data());
      sub_out.resize(count);
      const size_t aim = static_cast<size_t>(std::floor(static_cast<double>(count) / ratio)) / 3 * 3;
      float e = 0.0f;
      count = meshopt_simplify(sub_out.data(), sub_in.data(), sub_in.size(), sub_positions.data(), used,
                               3 * sizeof(float), aim, 1.0f, 0, &e);
      error += e * static_cast<double>(meshopt_simplifyScale(sub_positions.data(), used, 3 * sizeof(float))) /
               static_cast<double>(meshopt_simplifyScale(in_positions.data(), in_n, 3 * sizeof(float)));
      for (size_t i = 0; i < count; ++i) out[i] = sub_to_in[sub_out[i]];
    });
    if (count == before) break;  // nothing more could collapse
  }
  remap = {}, sub_to_in = {}, sub_out = {}, sub_positions = {};
  out.resize(count);
  // Back to the full mesh's vertex numbers.
  if (!base_to_full.empty()) {
    for (uint32_t& i : out) i = base_to_full[i];
    base_indices = {};
    base_positions = {};
    base_to_full = {};
  }
  // A small closed piece (a scan's floater) ends as two triangles back to back: drop such pairs.
  {
    std::vector<std::array<uint32_t, 4>> keys(count / 3);
    for (size_t t = 0; t < count / 3; ++t) {
      std::array<uint32_t, 3> k = {out[3 * t], out[3 * t + 1], out[3 * t + 2]};
      std::sort(k.begin(), k.end());
      keys[t] = {k[0], k[1], k[2], static_cast<uint32_t>(t)};
    }
    std::sort(keys.begin(), keys.end());
    std::vector<uint8_t> drop(count / 3, 0);
    for (size_t i = 0; i + 1 < keys.size(); ++i) {
      if (keys[i][0] == keys[i + 1][0] && keys[i][1] == keys[i + 1][1] && keys[i][2] == keys[i + 1][2]) {
        drop[keys[i][3]] = drop[keys[i + 1][3]] = 1;
      }
    }
    size_t kept = 0;
    for (size_t t = 0; t < count / 3; ++t) {
      if (drop[t]) continue;
      std::copy_n(&out[3 * t], 3, &out[3 * kept]);
      ++kept;
    }
    rep.dropped_triangles = count / 3 - kept;
    out.resize(3 * kept);
  }
  // Errors relative to the extent; the two passes' add up (a bound on the chain).
  rep.error = (static_cast<double>(error) + sloppy_error) *
              static_cast<double>(meshopt_simplifyScale(positions.data(), n, 3 * sizeof(float)));
  rep.indices = std::move(out);
  rep.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

io::ModelMesh SkinnedCopy(const io::ModelMesh& full, SimplifiedTriangles triangles, SimplifyReport* report) {
  CheckSkinnedMesh(full);
  const size_t n = full.vertex_count();
  SimplifyReport rep;
  if (triangles.all) {
    rep.vertices = n;
    rep.triangles = full.triangle_count();
    rep.source_vertex.resize(n);
    std::iota(rep.source_vertex.begin(), rep.source_vertex.end(), 0u);
    if (report) *report = std::move(rep);
    return full;
  }
  std::vector<uint32_t>& out = triangles.indices;
  for (uint32_t i : out) {
    if (i >= n) throw RigError("simplify: a simplified triangle refers to vertex " + std::to_string(i) + " of " + std::to_string(n));
  }
  rep.passes = triangles.passes;
  rep.dropped_triangles = triangles.dropped_triangles;
  rep.sloppy_triangles = triangles.sloppy_triangles;
  rep.error = triangles.error;

  // Compact the kept vertices (in first-use order, which also suits the GPU's vertex fetch).
  std::vector<uint32_t> remap(n);
  const size_t m = meshopt_optimizeVertexFetchRemap(remap.data(), out.data(), out.size(), n);
  if (m < 3) throw RigError("simplify: nothing of the mesh is left");
  io::ModelMesh s;
  s.indices.resize(out.size());
  meshopt_remapIndexBuffer(s.indices.data(), out.data(), out.size(), remap.data());
  s.positions.resize(3 * m);
  s.joints.resize(4 * m);
  s.weights.resize(4 * m);
  rep.source_vertex.assign(m, 0);
  for (size_t v = 0; v < n; ++v) {
    const uint32_t r = remap[v];
    if (r == ~0u) continue;
    rep.source_vertex[r] = static_cast<uint32_t>(v);
    std::copy_n(&full.positions[3 * v], 3, &s.positions[3 * size_t{r}]);
    std::copy_n(&full.joints[4 * v], 4, &s.joints[4 * size_t{r}]);
    std::copy_n(&full.weights[4 * v], 4, &s.weights[4 * size_t{r}]);
  }
  s.normals.resize(3 * m);
  ComputeVertexNormals(s.positions, s.indices, s.normals);
  for (size_t v = 0; v < m; ++v) {
    // A vertex left only in zero-area triangles, or in a fold the collapses made (its normal
    // against the full surface's there): the full mesh's normal.
    float* nv = &s.normals[3 * v];
    const float* nf = &full.normals[3 * size_t{rep.source_vertex[v]}];
    if (nv[0] * nf[0] + nv[1] * nf[1] + nv[2] * nf[2] <= 0.0f) {
      std::copy_n(nf, 3, nv);
      ++rep.normals_from_full;
    }
  }
  rep.vertices = m;
  rep.triangles = s.triangle_count();
  if (report) *report = std::move(rep);
  return s;
}

io::ModelMesh SimplifySkinnedMesh(const io::ModelMesh& full, size_t target_vertices, SimplifyReport* report,
                                  const SimplifyOptions& options) {
  CheckSkinnedMesh(full);
  return SkinnedCopy(full, SimplifyTriangles(full.positions, full.indices, target_vertices, options), report);
}

}  // namespace handrig
