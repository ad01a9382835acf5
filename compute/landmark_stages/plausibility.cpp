#include "compute/landmark_stages/plausibility.h"

#include <array>
#include <cstdio>

namespace handrig::stages {

namespace {
constexpr double kMinBoneMm = 1.0;  // the rig's shortest bone (compute/rig/skeleton.cpp)
}  // namespace

JobCheck PlausibilityJob::Validate() const {
  if (!joints) return {"joints: none"};
  if (!fingers) return {"fingers: none"};
  if (!strategy) return {"strategy: none"};
  return {};
}

void PlausibilityJob::Run() const {
  const auto& J = *joints;
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  const std::string advice = strategy->implausible_advice;
  const double hand_length = glm::length(J[2][3] - wrist);
  if (!(hand_length > 60.0 && hand_length < 400.0)) {
    char buf[120];
    std::snprintf(buf, sizeof(buf), "the middle finger's tip lies %.0f mm from the wrist", hand_length);
    throw HandError(std::string("the landmarks are not a hand's: ") + buf + advice);
  }
  std::array<double, 5> lines{};  // per finger its length: the thumb's chain, a finger's line
  for (int f = 0; f < 5; ++f) {
    const std::string name = FingerPhrase(f);
    // Fingertips lie beyond the palm, away from the wrist.
    if (J[f][3].z < wrist.z + 0.25 * hand_length) {
      throw HandError("the landmarks are not a hand's: " + name + "'s tip lies at the wrist's level" + advice);
    }
    // The paper's method as written has steps that can go wrong on a hand it otherwise reads (a
    // web hidden behind the palm's side in the (x, Hand norm) plot gives a root far down): paper
    // mode reports what it found with a note naming the step; the default mode refuses.
    // The thumb's line starts level with its web, which on a thumb laid along the index lies near
    // its tip: its length is the chain's, tip to CMC (a finger's line is its free part, which a
    // curled finger lacks).
    const double line = lines[f] = glm::length(J[f][3] - (f == 0 ? J[0][0] : bases[f]));
    if (line < 0.1 * hand_length || line > 0.75 * hand_length) {
      const std::string what = name + " is " + std::to_string(int(line)) + " mm long in a hand of " +
                               std::to_string(int(hand_length)) + " mm";
      if (!strategy->refuse_implausible) {
        note("paper step 1.4 (finger roots): " + what +
             ": a root is not at the finger's web, so its line (step 2.1) and joints are off; the default mode finds the webs on the surface");
      } else {
        throw HandError("the landmarks are not a hand's: " + what);
      }
    }
    const auto& js = (*fingers)[f].joint_s;
    if (!(js[0] < js[1] && js[1] < js[2] && js[2] < js[3])) {
      if (!strategy->refuse_implausible) {
        note("paper step 2.4 (finger joints): " + name + "'s joints are out of order along its line");
      } else {
        throw HandError("the landmarks are not a hand's: " + name + "'s joints are out of order" + advice);
      }
    }
    // A bone needs a length to carry a frame: joints that coincide (the paper's Finger boundary
    // with fewer extrema than joints) leave the rig nothing to place.
    static constexpr const char* kThumbJoints[] = {"CMC", "MCP", "IP", "tip"};
    static constexpr const char* kFingerJoints[] = {"MCP", "PIP", "DIP", "tip"};
    const char* const* joint_names = f == 0 ? kThumbJoints : kFingerJoints;
    for (int k = 0; k < 3; ++k) {
      const double gap = glm::length(J[f][k + 1] - J[f][k]);
      if (!(gap >= kMinBoneMm)) {
        char buf[64];
        std::snprintf(buf, sizeof(buf), "%.2f mm", gap);
        throw HandError(std::string(strategy->refuse_implausible ? "the landmarks are not a hand's: " : "paper step 2.4 (finger joints): ") +
                        name + "'s " + joint_names[k] + " and " + joint_names[k + 1] + " lie " + buf +
                        " apart (a bone needs 1 mm)" + advice);
      }
    }
  }
  // The middle finger is the longest: another finger's line (tip to web) far longer than the middle's
  // means that the "middle" tip is a curled finger's knuckle (a fist with the index pointing) or
  // the row's ends were swapped. Measured on accepted hands of all sources: at most 1.46 times
  // (a touching middle finger whose line starts high); a pointing hand's index 2.6 times.
  constexpr double kMaxToMiddle = 1.6;
  const double middle = lines[2];
  for (int f = 1; f < 5; ++f) {
    const double line = lines[f];
    if (f == 2 || !(middle > 0) || line <= kMaxToMiddle * middle) continue;
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%s is %.1f times as long as the middle finger (%.0f and %.0f mm): a curled finger shows its knuckle as a tip",
                  FingerPhrase(f).c_str(), line / middle, line, middle);
    if (!strategy->refuse_implausible) {
      note(std::string("paper step 1.4 (fingertips): ") + buf);
    } else {
      throw HandError(std::string("the landmarks are not a hand's: ") + buf + advice);
    }
  }
}

}  // namespace handrig::stages
