#include "tools/testkit/landmark_accuracy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "tools/synth/generate.h"
#include "tools/synth/random.h"

namespace handrig::bench {

synth::HandParams VariedHand(int i, size_t vertices, uint64_t seed_base) {
  synth::HandParams p;
  p.seed = seed_base + 7 * i + 3;
  p.length_mm = 150 + (i * 37) % 85;           // 150 .. 234 mm hands
  p.spread_deg = (i * 5) % 18;                 // 0 .. 17 deg
  p.flexion_deg = (i * 7) % 22;                // 0 .. 21 deg
  p.noise_mm = 0.03 + 0.04 * (i % 4);          // 0.03 .. 0.15 mm
  p.forearm_mm = (i * 41) % 130;               // 0 .. 129 mm
  p.hand = i % 2 ? Handedness::Left : Handedness::Right;
  p.orientation = i % 3 == 0 ? synth::OrientationMode::Paper : synth::OrientationMode::Random;
  p.target_vertices = vertices;
  return p;
}

synth::HandParams WideHand(int i, size_t vertices, uint64_t seed_base) {
  synth::HandParams p = VariedHand(i, vertices, seed_base);
  synth::Random rng(synth::StreamSeed(p.seed, synth::Stream::Pose) ^ 0x5eedull);
  p.length_mm = std::round(rng.Uniform(150.0, 230.0));
  p.bone_variation_pct = 12.0;
  p.web_fraction = std::round(rng.Uniform(0.33, 0.48) * 100.0) / 100.0;
  p.web_fraction_or_nearest = true;  // some hands' pads do not reach 0.33-0.4
  p.smooth = rng.Uniform() < 0.35;
  p.capped = rng.Uniform() < 0.35;
  const double forearm = rng.Uniform();
  p.forearm_mm = forearm < 0.3 ? 0.0 : forearm < 0.6 ? std::round(rng.Uniform(10.0, 40.0)) : std::round(rng.Uniform(100.0, 150.0));
  const double thumb = rng.Uniform();
  p.thumb_adduction = thumb < 0.3 ? 1.0 : thumb < 0.45 ? 0.5 : 0.0;
  p.touching = rng.Uniform() < 0.25;
  if (p.touching) {
    // Fingers in contact: spread 0, and the webs where the slot between them opens (0.3-0.55,
    // too far along for every --web value).
    p.spread_deg = 0.0;
    p.web_fraction = 0.0;
  }
  if (rng.Uniform() < 0.25) {
    p.low_poly_vertices = 3000;  // an artist's mesh: smooth, then Loop-subdivided
    p.smooth = true;
  }
  return p;
}

std::string HandVariantName(const synth::HandParams& p) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "seed %llu L%.0f", static_cast<unsigned long long>(p.seed), p.length_mm);
  std::string out = buf;
  auto add = [&](const char* fmt, double v) {
    std::snprintf(buf, sizeof(buf), fmt, v);
    out += buf;
  };
  if (p.bone_variation_pct > 0) add(" bones%.0f", p.bone_variation_pct);
  if (p.web_fraction > 0) add(" web%.2f", p.web_fraction);
  if (p.touching) out += " touching";
  else add(" spread%.0f", p.spread_deg);
  if (p.thumb_adduction > 0) add(" thumb-add%.1f", p.thumb_adduction);
  add(" f%.0f", p.forearm_mm);
  if (p.capped) out += " capped";
  if (p.smooth) out += " smooth";
  if (p.low_poly_vertices > 0) add(" lowpoly%.0f", static_cast<double>(p.low_poly_vertices));
  out += p.hand == Handedness::Left ? " left" : " right";
  return out;
}

WristProbe ProbeWrist(std::span<const float> positions, const LandmarkResult& found, const glm::dvec3& truth_wrist) {
  WristProbe p;
  const glm::dmat4& f = found.diagnostics.to_frame;
  double lo = 1e300;
  for (size_t i = 0; i + 2 < positions.size(); i += 3) {
    lo = std::min(lo, (f * glm::dvec4(positions[i], positions[i + 1], positions[i + 2], 1.0)).z);
  }
  const glm::dvec3 e = glm::dvec3(f * glm::dvec4(found.landmarks.joints[0], 1.0));
  const glm::dvec3 t = glm::dvec3(f * glm::dvec4(truth_wrist, 1.0));
  p.error = e - t;
  p.found_from_end = e.z - lo;
  p.truth_from_end = t.z - lo;
  p.from_proportions = found.diagnostics.wrist_from_proportions;
  return p;
}

HandResult EvaluateHand(const synth::HandParams& params, LandmarkFinder& finder, const LandmarkOptions& options) {
  synth::GeneratedHand g;
  try {
    g = synth::GenerateHand(params);
  } catch (const std::exception& e) {
    HandResult r;
    r.params = params;
    r.error = std::string("the generator failed: ") + e.what();
    return r;
  }
  return EvaluateHand(params, g, finder, options);
}

HandResult EvaluateHand(const synth::HandParams& params, const synth::GeneratedHand& g, LandmarkFinder& finder,
                        const LandmarkOptions& options) {
  HandResult r;
  r.params = params;
  const HandLandmarks& truth = *g.truth;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const LandmarkResult found = finder.Find(g.mesh.positions, g.mesh.indices, options);
    r.landmark_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.ok = true;
    r.hand_right = found.landmarks.hand == truth.hand;
    const double scale = MillimetresPerUnit(truth.units);
    for (int j = 0; j < kJointCount; ++j) {
      const glm::dvec3 t = truth.joints[j], e = found.landmarks.joints[j];
      r.joints[j].full = glm::length(e - t) * scale;
      r.joints[j].sigma = found.diagnostics.uncertainty_mm[j];
      const int parent = kJointParents[j];
      if (parent >= 0) {
        const glm::dvec3 bone = glm::normalize(t - truth.joints[parent]);
        r.joints[j].along = glm::dot(e - t, bone) * scale;
      } else {
        r.joints[j].along = r.joints[j].full;
      }
    }
    r.wrist = ProbeWrist(g.mesh.positions, found, truth.joints[0]);
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

std::string AccuracyTable(const std::vector<HandResult>& results) {
  // Groups: the wrist, tips, then per joint kind across fingers.
  struct Group {
    std::string name;
    std::vector<int> joints;
  };
  const std::vector<Group> groups = {
      {"tips (5)", {4, 9, 14, 19, 24}},
      {"DIP (4) / thumb IP", {8, 13, 18, 23, 3}},
      {"PIP (4)", {7, 12, 17, 22}},
      {"MCP (4) / thumb MCP", {6, 11, 16, 21, 2}},
      {"thumb CMC", {1}},
      {"finger CMC (4)", {5, 10, 15, 20}},
      {"wrist", {0}},
  };
  std::string out = "| joints | along the finger: mean / max (mm) | 3-D: mean / max (mm) |\n|---|---|---|\n";
  char buf[256];
  for (const Group& g : groups) {
    double along_sum = 0, along_max = 0, full_sum = 0, full_max = 0;
    int n = 0;
    for (const HandResult& r : results) {
      if (!r.ok) continue;
      for (int j : g.joints) {
        along_sum += std::abs(r.joints[j].along);
        along_max = std::max(along_max, std::abs(r.joints[j].along));
        full_sum += r.joints[j].full;
        full_max = std::max(full_max, r.joints[j].full);
        ++n;
      }
    }
    if (!n) continue;
    std::snprintf(buf, sizeof(buf), "| %s | %.2f / %.2f | %.2f / %.2f |\n", g.name.c_str(), along_sum / n, along_max,
                  full_sum / n, full_max);
    out += buf;
  }
  int ok = 0, hand = 0;
  for (const HandResult& r : results) {
    ok += r.ok;
    hand += r.ok && r.hand_right;
  }
  std::snprintf(buf, sizeof(buf), "\n%d of %zu hands found; handedness right in %d.\n", ok, results.size(), hand);
  out += buf;
  return out;
}

}  // namespace handrig::bench
