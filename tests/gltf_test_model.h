// Synthetic skinned hands for the glTF tests: five closed tubes, one around each finger's joint
// chain (wrist -> metacarpal -> ... -> tip), with distance-based skin weights, and a helper that
// pairs decoded vertices with the originals (Draco reorders vertices).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "core/hand_joints.h"
#include "core/hand_model.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/skin_weights.h"

namespace handrig::test {

struct TestHandOptions {
  int rings_per_bone = 6;                                  // tube rings along each bone
  int segments = 16;                                       // vertices around each ring
  io::SkeletonLayout layout = io::SkeletonLayout::Nested;  // file layout (joints keep nested parents)
  std::string name = "test-hand";                          // model name
};

// Hand-space joint positions (metres) of a right hand, fingers along -z, back of the hand +y.
inline std::array<glm::dvec3, kJointCount> TestJointPositions() {
  std::array<glm::dvec3, kJointCount> p{};
  p[0] = {0.0, 0.0, 0.0};
  // Thumb: angled out towards +x.
  p[1] = {0.022, -0.008, -0.025};
  p[2] = {0.045, -0.010, -0.052};
  p[3] = {0.062, -0.010, -0.078};
  p[4] = {0.074, -0.008, -0.100};
  const double base_x[4] = {0.022, 0.004, -0.014, -0.030};
  const double mcp_z[4] = {-0.090, -0.093, -0.088, -0.080};
  const double lengths[4][3] = {
      {0.040, 0.023, 0.021}, {0.045, 0.027, 0.022}, {0.042, 0.026, 0.022}, {0.033, 0.019, 0.019}};
  for (int f = 0; f < 4; ++f) {
    const int first = 5 + f * 5;
    p[first] = {base_x[f] * 0.6, 0.0, -0.025};
    p[first + 1] = {base_x[f], 0.0, mcp_z[f]};
    double z = mcp_z[f];
    for (int k = 0; k < 3; ++k) {
      z -= lengths[f][k];
      p[first + 2 + k] = {base_x[f] * (1.0 + 0.05 * (k + 1)), -0.002 * (k + 1), z};  // slight spread and flexion
    }
  }
  return p;
}

// Joint frames as WebXR defines them: -z along the bone towards the child, +y to the back of the hand.
inline std::array<glm::dmat4, kJointCount> TestJointFrames() {
  const auto p = TestJointPositions();
  std::array<glm::dmat4, kJointCount> frames{};
  for (int j = 0; j < kJointCount; ++j) {
    int child = -1;
    for (int c = 0; c < kJointCount; ++c) {
      if (kJointParents[c] == j) {
        child = c;
        break;
      }
    }
    if (j == 0) child = JointIndex(Joint::MiddleMetacarpal);
    const glm::dvec3 along = child >= 0 ? glm::normalize(p[child] - p[j]) : glm::normalize(p[j] - p[kJointParents[j]]);
    const glm::dvec3 z = -along;
    glm::dvec3 x = glm::normalize(glm::cross(glm::dvec3(0, 1, 0), z));
    const glm::dvec3 y = glm::cross(z, x);
    glm::dmat4 m(1.0);
    m[0] = glm::dvec4(x, 0);
    m[1] = glm::dvec4(y, 0);
    m[2] = glm::dvec4(z, 0);
    m[3] = glm::dvec4(p[j], 1);
    frames[j] = m;
  }
  return frames;
}

// The chain of joints a finger's tube follows.
inline std::vector<int> FingerChain(Finger f) {
  std::vector<int> chain = {0};
  for (int k = 0; k < FingerJointCount(f); ++k) chain.push_back(FingerFirstJoint(f) + k);
  return chain;
}

inline io::HandModel MakeTestHand(const TestHandOptions& options = {}) {
  io::HandModel model;
  model.name = options.name;
  const auto frames = TestJointFrames();
  model.joints.resize(kJointCount);
  for (int j = 0; j < kJointCount; ++j) {
    io::ModelJoint& joint = model.joints[j];
    joint.name = std::string(kJointNames[j]);
    joint.parent = kJointParents[j];
    const glm::dmat4 local = joint.parent < 0 ? frames[j] : glm::inverse(frames[joint.parent]) * frames[j];
    io::DecomposeRigid(local, joint.translation, joint.rotation, joint.name.c_str());
  }
  io::SetInverseBindFromPose(model);
  model.layout = options.layout;

  const auto p = TestJointPositions();
  io::ModelMesh& mesh = model.mesh;
  for (int f = 0; f < kFingerCount; ++f) {
    const std::vector<int> chain = FingerChain(static_cast<Finger>(f));
    // Centre line: rings along each bone of the chain, radius tapering from palm to tip.
    std::vector<glm::dvec3> centres;
    for (size_t b = 0; b + 1 < chain.size(); ++b) {
      for (int r = 0; r < options.rings_per_bone; ++r) {
        // The first bone starts a little away from the wrist, so the five tubes do not share points.
        const double t0 = b == 0 ? 0.25 : 0.0;
        const double t = t0 + (1.0 - t0) * double(r) / options.rings_per_bone;
        centres.push_back(glm::mix(p[chain[b]], p[chain[b + 1]], t));
      }
    }
    centres.push_back(p[chain.back()]);
    const uint32_t first = static_cast<uint32_t>(mesh.vertex_count());
    const int rings = static_cast<int>(centres.size());
    for (int r = 0; r < rings; ++r) {
      const glm::dvec3 c = centres[r];
      const glm::dvec3 along = glm::normalize(centres[std::min(r + 1, rings - 1)] - centres[std::max(r - 1, 0)]);
      const glm::dvec3 u = glm::normalize(glm::cross(along, glm::dvec3(0, 1, 0)));
      const glm::dvec3 v = glm::cross(u, along);
      const double radius = 0.009 - 0.004 * double(r) / (rings - 1);
      for (int s = 0; s < options.segments; ++s) {
        const double a = 2.0 * M_PI * s / options.segments;
        const glm::dvec3 q = c + radius * (std::cos(a) * u + std::sin(a) * v);
        mesh.positions.insert(mesh.positions.end(), {float(q.x), float(q.y), float(q.z)});
      }
    }
    // Caps: one vertex at each end of the tube, so every tube is closed.
    const glm::dvec3 start = centres.front() - 0.004 * glm::normalize(centres[1] - centres[0]);
    const glm::dvec3 end = centres.back() + 0.004 * glm::normalize(centres[rings - 1] - centres[rings - 2]);
    const uint32_t cap0 = static_cast<uint32_t>(mesh.vertex_count());
    mesh.positions.insert(mesh.positions.end(), {float(start.x), float(start.y), float(start.z)});
    const uint32_t cap1 = cap0 + 1;
    mesh.positions.insert(mesh.positions.end(), {float(end.x), float(end.y), float(end.z)});
    const int n = options.segments;
    for (int r = 0; r + 1 < rings; ++r) {
      for (int s = 0; s < n; ++s) {
        const uint32_t a = first + r * n + s, b = first + r * n + (s + 1) % n, c = a + n, d = b + n;
        mesh.indices.insert(mesh.indices.end(), {a, c, d, a, d, b});
      }
    }
    for (int s = 0; s < n; ++s) {
      // Same winding as the tube's triangles (outward normals), so each tube is one oriented manifold.
      mesh.indices.insert(mesh.indices.end(), {cap0, first + uint32_t(s), first + uint32_t((s + 1) % n)});
      const uint32_t last = first + uint32_t((rings - 1) * n);
      mesh.indices.insert(mesh.indices.end(), {cap1, last + uint32_t((s + 1) % n), last + uint32_t(s)});
    }
    // Weights: inverse squared distance to the chain's bone segments (a bone = joint -> next joint), top 4.
    for (uint32_t vtx = first; vtx < mesh.vertex_count(); ++vtx) {
      const glm::dvec3 q(mesh.positions[vtx * 3], mesh.positions[vtx * 3 + 1], mesh.positions[vtx * 3 + 2]);
      std::vector<std::pair<double, int>> influence;
      for (size_t b = 0; b + 1 < chain.size(); ++b) {
        const glm::dvec3 a = p[chain[b]], e = p[chain[b + 1]];
        const double t = std::clamp(glm::dot(q - a, e - a) / glm::dot(e - a, e - a), 0.0, 1.0);
        const double d = glm::distance(q, a + t * (e - a));
        influence.push_back({1.0 / (d * d + 1e-6), chain[b]});
      }
      std::sort(influence.begin(), influence.end(), std::greater<>());
      double sum = 0;
      for (size_t k = 0; k < 4 && k < influence.size(); ++k) sum += influence[k].first;
      for (size_t k = 0; k < 4; ++k) {
        const bool used = k < influence.size();
        mesh.joints.push_back(used ? uint16_t(influence[k].second) : uint16_t{0});
        mesh.weights.push_back(used ? float(influence[k].first / sum) : 0.0f);
      }
    }
  }
  nlohmann::json extras;
  extras["source"] = "synthetic-tubes.ply";
  extras["units"] = "mm";
  extras["hand"] = "right";
  for (int j = 0; j < kJointCount; ++j) {
    extras["joints"][std::string(kJointNames[j])] = {p[j].x * 1000, p[j].y * 1000, p[j].z * 1000};
  }
  for (int f = 0; f < kFingerCount; ++f) {
    const glm::dvec3 tip = p[FingerTipJoint(Finger(f))] * 1000.0;
    const glm::dvec3 base = p[FingerFirstJoint(Finger(f)) + 1] * 1000.0;
    extras["fingers"][std::string(kFingerNames[f])] = {
        {"tip", {tip.x, tip.y, tip.z}}, {"roots", {{base.x + 8, base.y, base.z}, {base.x - 8, base.y, base.z}}}};
  }
  extras["measurements_mm"] = {{"hand_length", 185.0}, {"hand_breadth", 84.5}};
  model.extras_json = extras.dump();
  return model;
}

// For each decoded vertex, the original vertex it came from: the nearest one, required to be
// within `tolerance` and unique (a bijection). Returns an empty vector when that fails, and the
// largest distance in `max_error`.
inline std::vector<uint32_t> MatchVertices(const std::vector<float>& original, const std::vector<float>& decoded,
                                           double tolerance, double* max_error) {
  const size_t n = original.size() / 3;
  if (decoded.size() != original.size()) return {};
  const double cell = tolerance * 2.0;
  auto key = [&](double x, double y, double z) {
    const int64_t i = int64_t(std::floor(x / cell)), j = int64_t(std::floor(y / cell)),
                  k = int64_t(std::floor(z / cell));
    return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791);
  };
  std::unordered_multimap<int64_t, uint32_t> grid;
  grid.reserve(n * 2);
  for (uint32_t v = 0; v < n; ++v) grid.emplace(key(original[v * 3], original[v * 3 + 1], original[v * 3 + 2]), v);
  std::vector<uint32_t> match(n);
  std::vector<uint8_t> used(n, 0);
  *max_error = 0.0;
  for (uint32_t v = 0; v < n; ++v) {
    const double x = decoded[v * 3], y = decoded[v * 3 + 1], z = decoded[v * 3 + 2];
    double best = tolerance;
    int64_t found = -1;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          auto range = grid.equal_range(key(x + dx * cell, y + dy * cell, z + dz * cell));
          for (auto it = range.first; it != range.second; ++it) {
            const uint32_t o = it->second;
            const double d = std::sqrt((original[o * 3] - x) * (original[o * 3] - x) +
                                       (original[o * 3 + 1] - y) * (original[o * 3 + 1] - y) +
                                       (original[o * 3 + 2] - z) * (original[o * 3 + 2] - z));
            if (d <= best) {
              best = d;
              found = o;
            }
          }
        }
      }
    }
    if (found < 0 || used[found]) return {};
    used[found] = 1;
    match[v] = uint32_t(found);
    *max_error = std::max(*max_error, best);
  }
  return match;
}

// The model's joints and weights as the writer stores them (io::CanonicalizeSkinWeights): what a
// reader of a lossless file gives back.
struct CanonicalSkin {
  std::vector<uint16_t> joints;
  std::vector<float> weights;
};
inline CanonicalSkin CanonicalSkinOf(const io::HandModel& model) {
  CanonicalSkin skin{model.mesh.joints, model.mesh.weights};
  io::CanonicalizeSkinWeights(skin.joints, skin.weights, model.mesh.vertex_count(), kJointCount);
  return skin;
}

}  // namespace handrig::test
