#include "tools/testkit/landmark_external.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "io/mesh/mesh_io.h"
#include "tools/testhands/mesh_edit.h"

namespace handrig::bench {
namespace {

using glm::dvec3;

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Generalised winding number (solid angles, Van Oosterom & Strackee 1983): ~1 inside a closed
// surface, ~0 outside; an open cut far from the point changes it little.
double WindingNumber(const io::Mesh& m, const dvec3& p) {
  double total = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    dvec3 v[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = m.indices[3 * t + k];
      v[k] = dvec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]) - p;
    }
    const double la = glm::length(v[0]), lb = glm::length(v[1]), lc = glm::length(v[2]);
    const double num = glm::dot(v[0], glm::cross(v[1], v[2]));
    const double den = la * lb * lc + glm::dot(v[0], v[1]) * lc + glm::dot(v[1], v[2]) * la + glm::dot(v[2], v[0]) * lb;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * 3.14159265358979323846);
}

// Bone-length means of the generator's adult hand (tools/synth/skeleton.cpp: consistent with
// Buryanov & Kotiuk 2010), metacarpal, proximal, middle, distal (joint to fingertip surface).
constexpr double kBones[kFingerCount][4] = {
    {46, 32, 0, 27}, {68, 40, 23, 21}, {65, 45, 27, 22}, {58, 42, 26, 22}, {53, 33, 19, 19}};
// A ratio within this factor of the mean ratio is plausible (individual proportions vary by
// about +-12 % per bone, so a ratio of two by up to ~25 %).
constexpr double kRatioTolerance = 1.3;

}  // namespace

JointClass ClassOf(int j) {
  if (j == 0) return JointClass::Wrist;
  const Finger f = *JointFinger(j);
  const int k = j - FingerFirstJoint(f);  // 0 = metacarpal (CMC)
  if (j == FingerTipJoint(f)) return JointClass::Tip;
  if (f == Finger::Thumb) return k == 0 ? JointClass::Cmc : k == 1 ? JointClass::Mcp : JointClass::Dip;
  return k == 0 ? JointClass::Cmc : k == 1 ? JointClass::Mcp : k == 2 ? JointClass::Pip : JointClass::Dip;
}

Plausibility CheckPlausibility(const io::Mesh& mesh, const std::array<dvec3, kJointCount>& j) {
  Plausibility p;
  char buf[256];
  for (int f = 0; f < kFingerCount; ++f) {
    const Finger fi = static_cast<Finger>(f);
    const int first = FingerFirstJoint(fi), tip = FingerTipJoint(fi);
    // The base of the chain runs away from the wrist in any pose (CMC -> MCP -> PIP/IP); further
    // out a finger may curl back, but no joint bends by more than 120 deg.
    for (int k = first; k < first + 2; ++k) {
      if (glm::length(j[k + 1] - j[0]) <= glm::length(j[k] - j[0])) {
        ++p.order_violations;
        std::snprintf(buf, sizeof(buf), "%s not farther from the wrist than %s", std::string(kJointNames[k + 1]).c_str(),
                      std::string(kJointNames[k]).c_str());
        p.notes.push_back(buf);
      }
    }
    for (int k = first + 1; k < tip; ++k) {
      const dvec3 a = j[k] - j[k - 1], b = j[k + 1] - j[k];
      if (glm::dot(a, b) < -0.5 * glm::length(a) * glm::length(b)) {
        ++p.order_violations;
        std::snprintf(buf, sizeof(buf), "%s bends back by more than 120 deg", std::string(kJointNames[k]).c_str());
        p.notes.push_back(buf);
      }
    }
    // Bones of the chain: metacarpal, proximal, (middle), distal.
    std::vector<double> len, mean;
    for (int k = first; k < tip; ++k) len.push_back(glm::length(j[k + 1] - j[k]));
    for (int b = 0; b < 4; ++b) {
      if (kBones[f][b] > 0) mean.push_back(kBones[f][b]);
    }
    for (size_t b = 0; b + 1 < len.size(); ++b) {
      const double ratio = len[b + 1] / std::max(len[b], 1e-9), expected = mean[b + 1] / mean[b];
      if (ratio > expected * kRatioTolerance || ratio < expected / kRatioTolerance) {
        ++p.ratio_violations;
        std::snprintf(buf, sizeof(buf), "%s: bone %zu/%zu length ratio %.2f outside %.2f..%.2f", std::string(kFingerNames[f]).c_str(),
                      b + 2, b + 1, ratio, expected / kRatioTolerance, expected * kRatioTolerance);
        p.notes.push_back(buf);
      }
    }
  }
  for (int k = 1; k < kJointCount; ++k) {
    if (ClassOf(k) == JointClass::Tip) continue;
    const double w = WindingNumber(mesh, j[k]);
    if (w < 0.5) {
      ++p.outside;
      std::snprintf(buf, sizeof(buf), "%s outside the surface (winding number %.2f)", std::string(kJointNames[k]).c_str(), w);
      p.notes.push_back(buf);
    }
  }
  return p;
}

ScoredHand ScoreGenerated(const HandResult& r, size_t vertices) {
  ScoredHand s;
  s.source = "generator";
  s.name = HandVariantName(r.params);
  s.vertices = vertices;
  s.ok = r.ok;
  s.error = r.error;
  s.hand_right = r.hand_right;
  s.has_joint_truth = true;
  s.joints = r.joints;
  s.wrist = r.wrist;
  s.landmark_ms = r.landmark_ms;
  return s;
}

ScoredHand ScoreTestHand(const testhands::TestHand& h, LandmarkFinder& finder, const LandmarkOptions& options) {
  ScoredHand s;
  s.source = h.source;
  s.name = h.name;
  s.held_back = h.held_back;
  s.vertices = h.mesh.vertex_count();
  s.has_joint_truth = h.joints.has_value();
  const double scale = MillimetresPerUnit(h.units);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const LandmarkResult found = finder.Find(h.mesh.positions, h.mesh.indices, options);
    s.landmark_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    s.ok = true;
    s.hand_right = found.landmarks.hand == h.hand;
    const auto& e = found.landmarks.joints;
    for (int k = 0; k < kJointCount; ++k) {
      s.joints[k].sigma = found.diagnostics.uncertainty_mm[k];
      if (h.joints && h.tip_joints_inside && ClassOf(k) == JointClass::Tip) {
        // The surface tip, along the truth's DIP -> surface tip; the source's tip joint apart.
        const int f = static_cast<int>(*JointFinger(k));
        const dvec3 st = h.surface_tips[f], dip = (*h.joints)[k - 1], tj = (*h.joints)[k];
        s.joints[k].full = glm::length(e[k] - st) * scale;
        s.joints[k].along = glm::dot(e[k] - st, glm::normalize(st - dip)) * scale;
        s.tip_joints[f].sigma = s.joints[k].sigma;
        s.tip_joints[f].full = glm::length(e[k] - tj) * scale;
        s.tip_joints[f].along = glm::dot(e[k] - tj, glm::normalize(tj - dip)) * scale;
        s.has_tip_joints = true;
      } else if (h.joints) {
        const dvec3 t = (*h.joints)[k];
        s.joints[k].full = glm::length(e[k] - t) * scale;
        const int parent = kJointParents[k];
        s.joints[k].along = parent >= 0 ? glm::dot(e[k] - t, glm::normalize(t - (*h.joints)[parent])) * scale : s.joints[k].full;
      } else if (ClassOf(k) == JointClass::Tip) {
        const dvec3 t = h.surface_tips[static_cast<int>(*JointFinger(k))];
        s.joints[k].full = glm::length(e[k] - t) * scale;
        s.joints[k].along = glm::dot(e[k] - t, glm::normalize(t - e[k - 1])) * scale;
      }
    }
    if (h.joints) s.wrist = ProbeWrist(h.mesh.positions, found, (*h.joints)[0]);
    s.plausibility = CheckPlausibility(h.mesh, e);
  } catch (const std::exception& ex) {
    s.error = ex.what();
  }
  return s;
}

std::string ClassTable(const std::string& title, const std::vector<ScoredHand>& hands) {
  // Issue 11's targets per class (tips in 3-D, the others along the finger).
  constexpr std::array<const char*, kJointClassCount> kTargets = {"3-D <= 1.5", "<= 3", "<= 3", "<= 5", "-", "-"};
  // The last column: how many of the 3-D errors lie within one and two of the uncertainties the
  // finder reported (joint_uncertainty_mm), a check that they mean what they say.
  std::string out = "**" + title +
                    "**\n\n| joints | along the finger: median / max (mm) | 3-D: median / max (mm) | joints scored | target (mm) | 3-D within 1 / 2 reported sigma |\n"
                    "|---|---|---|---|---|---|\n";
  char buf[512];
  for (int c = 0; c < kJointClassCount; ++c) {
    std::vector<double> along, full;
    size_t within1 = 0, within2 = 0;
    for (const ScoredHand& h : hands) {
      if (!h.ok) continue;
      for (int k = 0; k < kJointCount; ++k) {
        if (static_cast<int>(ClassOf(k)) != c) continue;
        if (!h.has_joint_truth && ClassOf(k) != JointClass::Tip) continue;
        along.push_back(std::abs(h.joints[k].along));
        full.push_back(h.joints[k].full);
        within1 += h.joints[k].full <= h.joints[k].sigma;
        within2 += h.joints[k].full <= 2.0 * h.joints[k].sigma;
      }
    }
    if (along.empty()) {
      const bool any = std::any_of(hands.begin(), hands.end(), [](const ScoredHand& h) { return h.ok; });
      const char* why = any ? "no truth" : "none accepted";
      std::snprintf(buf, sizeof(buf), "| %s | %s | %s | 0 | %s | - |\n", kJointClassNames[c], why, why, kTargets[c]);
    } else {
      std::snprintf(buf, sizeof(buf), "| %s | %.2f / %.2f | %.2f / %.2f | %zu | %s | %.0f %% / %.0f %% |\n", kJointClassNames[c],
                    Median(along), *std::max_element(along.begin(), along.end()), Median(full),
                    *std::max_element(full.begin(), full.end()), along.size(), kTargets[c],
                    100.0 * within1 / along.size(), 100.0 * within2 / along.size());
    }
    out += buf;
  }
  {
    // The source's own tip joints (inside the fingertips), against the found tips: a convention gap.
    std::vector<double> along, full;
    for (const ScoredHand& h : hands) {
      if (!h.ok || !h.has_tip_joints) continue;
      for (const JointError& t : h.tip_joints) along.push_back(std::abs(t.along)), full.push_back(t.full);
    }
    if (!along.empty()) {
      std::snprintf(buf, sizeof(buf), "| tip joint of the source (inside the tip; not a target) | %.2f / %.2f | %.2f / %.2f | %zu | - | - |\n",
                    Median(along), *std::max_element(along.begin(), along.end()), Median(full),
                    *std::max_element(full.begin(), full.end()), along.size());
      out += buf;
    }
  }
  int ok = 0, right = 0, order = 0, outside = 0, ratio = 0;
  double ms = 0;
  for (const ScoredHand& h : hands) {
    ok += h.ok;
    right += h.ok && h.hand_right;
    order += h.plausibility.order_violations;
    outside += h.plausibility.outside;
    ratio += h.plausibility.ratio_violations;
    ms = std::max(ms, h.landmark_ms);
  }
  std::snprintf(buf, sizeof(buf),
                "\n%d of %zu hands accepted, handedness right in %d; plausibility over the accepted: %d order, %d "
                "outside-the-surface, %d bone-ratio violations; slowest %.0f ms.\n",
                ok, hands.size(), right, order, outside, ratio, ms);
  out += buf;
  for (const ScoredHand& h : hands) {
    if (!h.ok) out += "- refused " + h.name + ": " + h.error + "\n";
    else if (!h.hand_right) out += "- wrong hand: " + h.name + "\n";
  }
  return out;
}

StabilityReport CheckStability(const io::Mesh& mesh, Units units, LandmarkFinder& finder, const LandmarkOptions& options,
                               uint64_t seed, double jitter_mm, int renumberings) {
  StabilityReport rep;
  const double scale = MillimetresPerUnit(units);
  std::array<dvec3, kJointCount> base{};
  try {
    base = finder.Find(mesh.positions, mesh.indices, options).landmarks.joints;
    rep.base_ok = true;
  } catch (const std::exception& e) {
    rep.base_error = e.what();
  }
  auto run = [&](const std::string& name, const io::Mesh& m) {
    StabilityVariant v;
    v.name = name;
    try {
      const auto joints = finder.Find(m.positions, m.indices, options).landmarks.joints;
      v.ok = true;
      for (int k = 0; k < kJointCount && rep.base_ok; ++k) {
        const double d = glm::length(joints[k] - base[k]) * scale;
        if (d > v.max_move_mm) v.max_move_mm = d, v.worst_joint = k;
      }
    } catch (const std::exception& e) {
      v.error = e.what();
    }
    if (v.ok != rep.base_ok) ++rep.refusals;
    else if (!v.ok) ++rep.refusals;
    if (v.ok && rep.base_ok) rep.max_move_mm = std::max(rep.max_move_mm, v.max_move_mm);
    rep.variants.push_back(v);
  };
  // Apart first (which one moves the joints), then together.
  run("renumbered", testhands::RenumberVertices(mesh, seed));
  {
    io::Mesh m = mesh;
    testhands::JitterVertices(m, jitter_mm / scale, seed + 1000);
    run("jitter", m);
  }
  for (int i = 0; i < renumberings; ++i) {
    io::Mesh m = testhands::RenumberVertices(mesh, seed + 1 + i);
    testhands::JitterVertices(m, jitter_mm / scale, seed + 1001 + i);
    run("renumbered+jitter", m);
  }
  run("ply", io::ReadPlyFromMemory(io::WritePlyToMemory(mesh), "stability.ply"));
  run("obj", io::ReadObjFromMemory(io::WriteObjToMemory(mesh), "stability.obj"));
  run("stl", io::ReadStlFromMemory(io::WriteStlToMemory(mesh), "stability.stl"));
  if (!rep.base_ok) ++rep.refusals;
  return rep;
}

}  // namespace handrig::bench
