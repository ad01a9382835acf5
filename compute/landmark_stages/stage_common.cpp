#include "compute/landmark_stages/stage_common.h"

#include <algorithm>

#include "compute/mesh_boundary.h"
#include "core/parallel_for.h"

namespace handrig::stages {

Moments StagePasses::RunMoments(std::span<const float> positions, const glm::dmat4& transform, double z_min) const {
  Moments m;
  MomentsJob job{positions, ToFloat(transform), static_cast<float>(z_min), &m};
  if (moments) {
    moments->Run(job, *mesh);
    AddDevice("moments", moments->last_device_ms());
  } else {
    job.Run(threads);
  }
  return m;
}

void StagePasses::RunProfile(ProfileJob& job) const {
  if (profile) {
    profile->Run(job, *mesh);
    AddDevice("profile", profile->last_device_ms());
  } else {
    job.Run(threads);
  }
}

void StagePasses::RunHandNorm(HandNormJob& job) const {
  if (norm) {
    norm->Run(job, *mesh);
    AddDevice("hand_norm", norm->last_device_ms());
  } else {
    job.Run(threads);
  }
}

void StagePasses::AddDevice(const std::string& name, double ms) const {
  if (!device_ms) return;
  for (auto& [n, v] : *device_ms) {
    if (n == name) {
      v += ms;
      return;
    }
  }
  device_ms->emplace_back(name, ms);
}

void FramePositions(std::span<const float> positions, const glm::dmat4& frame, unsigned threads, std::span<float> framed) {
  const size_t n = positions.size() / 3;
  const glm::mat4 m = ToFloat(frame);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned) {
    for (size_t i = b; i < e; ++i) {
      const glm::vec4 q = m * glm::vec4(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0f);
      framed[3 * i] = q.x;
      framed[3 * i + 1] = q.y;
      framed[3 * i + 2] = q.z;
    }
  });
}

// A sample taken by index would make the result depend on the vertex and triangle order of the file.
double MeanEdgeLength(std::span<const float> positions, std::span<const uint32_t> indices, double mm_per_unit, unsigned threads_in) {
  const size_t tris = indices.size() / 3;
  if (!tris) return 0.5;
  const unsigned threads = ResolveThreads(threads_in);
  std::vector<double> sums(threads, 0.0);
  ParallelFor(tris, threads, [&](size_t b, size_t e, unsigned t) {
    double sum = 0;
    for (size_t i = b; i < e; ++i) sum += TriangleEdgeLengths(positions, &indices[3 * i]);
    sums[t] = sum;
  });
  double sum = 0;
  for (double v : sums) sum += v;
  return MeanEdgeFromSum(sum, tris, mm_per_unit);
}

double MeanEdgeFromSum(double edge_length_sum, size_t triangles, double mm_per_unit) {
  if (!triangles) return 0.5;
  const double mean_edge = edge_length_sum * mm_per_unit / (3.0 * static_cast<double>(triangles));
  return mean_edge > 0 ? mean_edge : 0.5;
}

std::pair<double, double> RangeAlong(std::span<const float> positions, const dvec3& dir, double offset, unsigned threads_in) {
  const size_t n = positions.size() / 3;
  const unsigned threads = ResolveThreads(threads_in);
  std::vector<std::pair<double, double>> r(threads, {1e300, -1e300});
  // Four running extremes per range (min and max are exact, so their grouping cannot change
  // the result): one pair's compare-and-select chain would bound the loop.
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned t) {
    double lo[4] = {1e300, 1e300, 1e300, 1e300}, hi[4] = {-1e300, -1e300, -1e300, -1e300};
    const float* p = positions.data();
    auto along = [&](size_t i) { return glm::dot(dvec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]), dir); };
    size_t i = b;
    for (; i + 4 <= e; i += 4) {
      for (int k = 0; k < 4; ++k) {
        const double v = along(i + k);
        lo[k] = std::min(lo[k], v);
        hi[k] = std::max(hi[k], v);
      }
    }
    for (; i < e; ++i) {
      const double v = along(i);
      lo[0] = std::min(lo[0], v);
      hi[0] = std::max(hi[0], v);
    }
    r[t] = {std::min(std::min(lo[0], lo[1]), std::min(lo[2], lo[3])), std::max(std::max(hi[0], hi[1]), std::max(hi[2], hi[3]))};
  });
  double lo = 1e300, hi = -1e300;
  for (const auto& [a, b] : r) lo = std::min(lo, a), hi = std::max(hi, b);
  return {lo + offset, hi + offset};
}

Axial AxialProfile(std::span<const float> positions, const StagePasses& passes, const glm::dmat4& frame, double z_lo,
                   double z_hi, uint32_t bins) {
  ProfileAxis axis;
  axis.origin = glm::vec3(0.0f);
  axis.axis = glm::vec3(0, 0, 1);
  axis.t_dir = glm::vec3(0, 1, 0);
  axis.w_dir = glm::vec3(1, 0, 0);
  axis.s_min = static_cast<float>(z_lo);
  axis.s_max = static_cast<float>(z_hi);
  ProfileBuffers out;
  out.Resize(1, bins);
  ProfileJob job;
  job.positions = positions;
  job.to_frame = ToFloat(frame);
  job.axes = std::span<const ProfileAxis>(&axis, 1);
  job.bins = bins;
  job.nearest_only = false;
  out.Attach(job);
  passes.RunProfile(job);
  Axial a;
  a.z0 = z_lo;
  a.dz = (z_hi - z_lo) / bins;
  a.breadth.resize(bins);
  a.thickness.resize(bins);
  a.xc.resize(bins);
  a.yc.resize(bins);
  a.count = out.count;
  for (uint32_t b = 0; b < bins; ++b) {
    if (!out.count[b]) continue;
    if (a.first < 0) a.first = static_cast<int>(b);
    a.last = static_cast<int>(b);
    a.breadth[b] = out.w_max[b] - out.w_min[b];
    a.thickness[b] = out.t_max[b] - out.t_min[b];
    a.xc[b] = 0.5f * (out.w_max[b] + out.w_min[b]);
    a.yc[b] = 0.5f * (out.t_max[b] + out.t_min[b]);
  }
  return a;
}

dvec3 WristCentre(std::span<const float> framed, const Axial& axial, double z) {
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  if (!framed.empty()) {
    const size_t n = framed.size() / 3;
    for (size_t i = 0; i < n; ++i) {
      if (std::abs(framed[3 * i + 2] - z) > 1.5) continue;
      x0 = std::min<double>(x0, framed[3 * i]);
      x1 = std::max<double>(x1, framed[3 * i]);
      y0 = std::min<double>(y0, framed[3 * i + 1]);
      y1 = std::max<double>(y1, framed[3 * i + 1]);
    }
    if (x1 >= x0) return dvec3(0.5 * (x0 + x1), 0.5 * (y0 + y1), z);
  }
  const Axial& a = axial;
  double x = 0, y = 0;
  int n = 0;
  const int b0 = static_cast<int>((z - a.z0) / a.dz);
  for (int b = b0 - 2; b <= b0 + 2; ++b) {
    if (b >= 0 && b < static_cast<int>(a.count.size()) && a.count[b]) {
      x += a.xc[b];
      y += a.yc[b];
      ++n;
    }
  }
  return dvec3(n ? x / n : 0, n ? y / n : 0, z);
}

uint32_t NearestVertex(std::span<const float> framed, const dvec3& p, double max_distance) {
  const size_t n = framed.size() / 3;
  const unsigned threads = ResolveThreads(0);
  // Per thread its nearest (the lowest index among equals), then the nearest of those: the
  // same vertex as one loop over all.
  std::vector<std::pair<double, uint32_t>> best(threads, {max_distance * max_distance, UINT32_MAX});
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned t) {
    auto& [bd, bv] = best[t];
    for (size_t i = b; i < e; ++i) {
      const double dx = framed[3 * i] - p.x, dy = framed[3 * i + 1] - p.y, dz = framed[3 * i + 2] - p.z;
      const double d = dx * dx + dy * dy + dz * dz;
      if (d < bd) {
        bd = d;
        bv = static_cast<uint32_t>(i);
      }
    }
  });
  std::pair<double, uint32_t> out = best[0];
  for (const auto& c : best) {
    if (c.second != UINT32_MAX && (out.second == UINT32_MAX || c.first < out.first)) out = c;
  }
  return out.second;
}

}  // namespace handrig::stages
