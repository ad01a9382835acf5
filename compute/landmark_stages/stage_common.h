// What the landmark stages share: the GPU passes (or their CPU references), the paper-frame
// positions, and small geometric helpers over the whole mesh. Every helper visits every vertex
// (or triangle) so that no result depends on the vertex order of the file.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "compute/device_mesh.h"
#include "compute/hand_norm.h"
#include "compute/moments.h"
#include "compute/profile.h"
#include "core/job_check.h"

namespace handrig::stages {

using glm::dvec3;
inline constexpr double kPi = 3.14159265358979323846;

// The passes a stage may run: on the GPU when `mesh` is set (the passes then too), else the CPU
// references with `threads`. Device times are summed per pass name into `device_ms`.
struct StagePasses {
  MomentsPass* moments = nullptr;    // GPU moments, or null
  HandNormPass* norm = nullptr;      // GPU Hand norm, or null
  ProfilePass* profile = nullptr;    // GPU profiles, or null
  const DeviceMesh* mesh = nullptr;  // the positions on the device (null: CPU references)
  unsigned threads = 0;              // CPU threads (0: all)
  std::vector<std::pair<std::string, double>>* device_ms = nullptr;  // out, optional: per pass name

  Moments RunMoments(std::span<const float> positions, const glm::dmat4& transform, double z_min) const;
  void RunProfile(ProfileJob& job) const;
  void RunHandNorm(HandNormJob& job) const;
  void AddDevice(const std::string& name, double ms) const;
};

// For the stages' Validate(): the first finger (thumb = 0) whose vertex in `what` is none of a
// mesh of n vertices, as the reason; else valid.
inline JobCheck CheckFingerVertices(const char* what, const std::array<uint32_t, 5>& v, size_t n) {
  for (int f = 0; f < 5; ++f) {
    if (v[f] >= n) {
      return {std::string(what) + ": finger " + std::to_string(f) + "'s is vertex " + std::to_string(v[f]) + " of " +
              std::to_string(n)};
    }
  }
  return {};
}
inline JobCheck CheckFingerVertices(const char* what, const std::array<std::array<uint32_t, 2>, 5>& v, size_t n) {
  for (int f = 0; f < 5; ++f) {
    for (int s = 0; s < 2; ++s) {
      if (v[f][s] >= n) {
        return {std::string(what) + ": finger " + std::to_string(f) + "'s " + (s == 0 ? "radial" : "ulnar") + " one is vertex " +
                std::to_string(v[f][s]) + " of " + std::to_string(n)};
      }
    }
  }
  return {};
}
// "<what>: N floats, not one or more xyz triples" when `p` is not that; else valid.
inline JobCheck CheckPositions(const char* what, std::span<const float> p) {
  if (p.size() % 3 == 0 && !p.empty()) return {};
  return {std::string(what) + ": " + std::to_string(p.size()) + " floats, not one or more xyz triples"};
}

inline glm::mat4 ToFloat(const glm::dmat4& m) { return glm::mat4(m); }
inline dvec3 Vertex(std::span<const float> p, uint32_t i) { return {p[3 * i], p[3 * i + 1], p[3 * i + 2]}; }

// The finger profiles' silhouettes reach the neighbouring bins (ProfileJob::spill): without it a
// vertex crossing a bin edge under a few micrometres of noise moves a bin's extreme by up to the
// surface's slope times the bin, and every joint cue read from the silhouettes with it. 2 halved
// the joints' moves under 5 um of noise (bench_landmarks --stability; 6 kept less of that for the
// same cost in accuracy: MCP 3-D median 4.45 -> 4.9-5.0 mm on the generator, iwer unchanged). The
// axial profile keeps its bins hard: spilled, its breadth moved the wrist and turned one
// generator hand's frame to the wrong palm side.
inline constexpr float kProfileSpill = 2.0f;

// Positions in the paper frame (float xyz per vertex), as the stages after the frame read them.
void FramePositions(std::span<const float> positions, const glm::dmat4& frame, unsigned threads, std::span<float> framed);
inline dvec3 Framed(std::span<const float> framed, uint32_t v) { return {framed[3 * v], framed[3 * v + 1], framed[3 * v + 2]}; }

// Mean triangle edge length over every triangle (mm); 0.5 without triangles.
double MeanEdgeLength(std::span<const float> positions, std::span<const uint32_t> indices, double mm_per_unit, unsigned threads);
// The same from its sum of TriangleEdgeLengths (MeshBoundaryJob::edge_length_sum).
double MeanEdgeFromSum(double edge_length_sum, size_t triangles, double mm_per_unit);
// Smallest and largest dot(p, dir) + offset over every vertex.
std::pair<double, double> RangeAlong(std::span<const float> positions, const dvec3& dir, double offset, unsigned threads);

// Axial profile along a frame's z: breadth (x extent), thickness (y extent), centres, counts.
struct Axial {
  double z0 = 0, dz = 1;                      // low edge of bin 0 and bin width (mm)
  std::vector<float> breadth, thickness, xc, yc;  // per bin (mm)
  std::vector<uint32_t> count;                // vertices per bin
  int first = -1, last = -1;                  // occupied bins
};
Axial AxialProfile(std::span<const float> positions, const StagePasses& passes, const glm::dmat4& frame, double z_lo,
                   double z_hi, uint32_t bins);

// The centre of the hand's cross-section at z (paper frame): from the paper-frame positions when
// given and some lie within 1.5 mm of z, else from the axial profile.
dvec3 WristCentre(std::span<const float> framed, const Axial& axial, double z);
// The vertex nearest to p within max_distance (UINT32_MAX if none).
uint32_t NearestVertex(std::span<const float> framed, const dvec3& p, double max_distance);

}  // namespace handrig::stages
