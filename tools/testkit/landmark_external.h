// Landmark accuracy and stability on hands from any source: the generator (exact truth), the
// iwer-derived hands (joint truth), the WebXR generic hand (its skin's joints; tips against the
// surface tips, its own tip joints inside the fingertips apart) and the MakeHuman-derived ones
// (surface tips only; joints scored for plausibility). Shared by bench_landmarks and tests/landmark_external_test.cpp.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "compute/landmark_finder.h"
#include "tools/testkit/landmark_accuracy.h"
#include "tools/testhands/test_hand.h"

namespace handrig::bench {

// Joint classes of the accuracy table.
enum class JointClass { Tip, Dip, Pip, Mcp, Cmc, Wrist };
inline constexpr int kJointClassCount = 6;
inline constexpr std::array<const char*, kJointClassCount> kJointClassNames = {
    "tip (5)", "DIP (4) / thumb IP", "PIP (4)", "MCP (4) / thumb MCP", "CMC (4) / thumb CMC", "wrist"};
JointClass ClassOf(int joint);

// Plausibility of found joints where there is no joint truth.
struct Plausibility {
  int order_violations = 0;   // CMC, MCP, PIP/IP not increasingly far from the wrist; a joint bent back > 120 deg
  int outside = 0;            // joints (not tips) outside the surface (winding number < 0.5)
  int ratio_violations = 0;   // bone-length ratios outside published ranges (see .cpp)
  std::vector<std::string> notes;  // what was violated
};

struct ScoredHand {
  std::string source, name;
  bool held_back = false;
  size_t vertices = 0;
  bool ok = false;           // the finder accepted the scan
  std::string error;         // its refusal otherwise
  bool hand_right = false;   // detected handedness matches
  bool has_joint_truth = false;
  std::array<JointError, kJointCount> joints{};  // vs the truth (all joints; tips vs the surface tips where the
                                                 // source's tip joints lie inside) or, without it, tips only
  bool has_tip_joints = false;                   // tip_joints scored (the source's tip joints lie inside)
  std::array<JointError, kFingerCount> tip_joints{};  // found tips vs the source's own tip joints
  WristProbe wrist;           // the wrist in the found frame (joint truth only)
  Plausibility plausibility;  // computed on every accepted hand
  double landmark_ms = 0;
};

ScoredHand ScoreGenerated(const HandResult& r, size_t vertices);
ScoredHand ScoreTestHand(const testhands::TestHand& hand, LandmarkFinder& finder, const LandmarkOptions& options);

// Plausibility of joints (mesh units) on a mesh.
Plausibility CheckPlausibility(const io::Mesh& mesh, const std::array<glm::dvec3, kJointCount>& joints);

// A Markdown table for one row group: per joint class the median and max of |along the
// finger| and of 3-D error (joints without truth are left out), then accepted / refused with
// the refusals' messages and the plausibility counts.
std::string ClassTable(const std::string& title, const std::vector<ScoredHand>& hands);

// Stability (issue 11): the same surface renumbered with sub-resolution jitter, and written as
// PLY, OBJ and STL, read back and found again. Joint moves are against the original's joints.
struct StabilityVariant {
  std::string name;         // "renumbered", "jitter", "renumbered+jitter" (per renumbering), "ply", "obj", "stl"
  bool ok = false;
  std::string error;
  double max_move_mm = 0;   // over the 25 joints
  int worst_joint = -1;
};
struct StabilityReport {
  bool base_ok = false;
  std::string base_error;
  std::vector<StabilityVariant> variants;
  double max_move_mm = 0;   // over the accepted variants
  int refusals = 0;         // variants refused (or whose acceptance differs from the base's)
};
// jitter_mm: per-coordinate Gaussian sigma in mm (converted to the mesh's units); renumberings:
// renumbered and jittered copies with different seeds.
StabilityReport CheckStability(const io::Mesh& mesh, Units units, LandmarkFinder& finder, const LandmarkOptions& options,
                               uint64_t seed, double jitter_mm = 0.005, int renumberings = 1);

}  // namespace handrig::bench
