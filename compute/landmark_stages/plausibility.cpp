#include "compute/landmark_stages/plausibility.h"

#include <cstdio>

namespace handrig::stages {

bool PlausibilityJob::Validate() const { return joints && fingers && strategy; }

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
  for (int f = 0; f < 5; ++f) {
    const std::string name(kFingerNames[f]);
    // Fingertips lie beyond the palm, away from the wrist.
    if (J[f][3].z < wrist.z + 0.25 * hand_length) {
      throw HandError("the landmarks are not a hand's: the " + name + " tip lies at the wrist's level" + advice);
    }
    // The paper's method as written has steps that can go wrong on a hand it otherwise reads (a
    // web hidden behind the palm's side in the (x, Hand norm) plot gives a root far down): paper
    // mode reports what it found with a note naming the step; the default mode refuses.
    const double line = glm::length(J[f][3] - bases[f]);
    if (line < 0.1 * hand_length || line > 0.75 * hand_length) {
      const std::string what = "the " + name + " finger is " + std::to_string(int(line)) + " mm long in a hand of " +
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
        note("paper step 2.4 (finger joints): the " + name + " finger's joints are out of order along its line");
      } else {
        throw HandError("the landmarks are not a hand's: the " + name + " finger's joints are out of order" + advice);
      }
    }
  }
}

}  // namespace handrig::stages
