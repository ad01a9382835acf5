#include "compute/landmark_stages/palm_side.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include "core/parallel_for.h"

namespace handrig::stages {

JobCheck PalmSideJob::Validate() const {
  const size_t n = framed.size() / 3;
  if (JobCheck c = CheckPositions("framed", framed); !c) return c;
  if (!to_frame) return {"to_frame: none"};
  if (!centroid) return {"centroid: none"};
  if (!origin) return {"origin: none"};
  if (!bases) return {"bases: none"};
  if (!boundary) return {"boundary: none"};
  if (!right) return {"right: none"};
  if (JobCheck c = CheckFingerVertices("tips", tips, n); !c) return c;
  if (JobCheck c = CheckFingerVertices("roots", roots, n); !c) return c;
  if (boundary->envelope.size() != boundary->envelope_vertex.size()) {
    return {"boundary: " + std::to_string(boundary->envelope.size()) + " envelope bins and " +
            std::to_string(boundary->envelope_vertex.size()) + " envelope vertices"};
  }
  return {};
}

void PalmSideJob::Run() const {
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  // In the current frame y is the palm normal with an arbitrary sign. Palmar is where the thumb
  // sits (it opposes towards the palm) and where the fingers curl (flexion).
  const dvec3 thumb_tip = P(tips[0]);
  const dvec3 thumb_web = P(roots[0][1]);
  double thumb_cue = (thumb_tip.y - centroid->y) + 0.5 * (thumb_web.y - centroid->y);
  double flex_cue = 0;
  for (int f = 1; f < 5; ++f) {
    const dvec3 tip = P(tips[f]);
    const dvec3 base = 0.5 * (P(roots[f][0]) + P(roots[f][1]));
    flex_cue += tip.y - base.y;
  }
  const double palmar_y = thumb_cue + 0.5 * flex_cue;  // > 0: palmar is +y
  bool flip = palmar_y > 0;
  const double thumb_x = P(tips[0]).x - P(tips[2]).x;
  if (hand) {
    // The user says which hand: the thumb's side then fixes the palm side.
    const bool want_right = *hand == Handedness::Right;
    // After the (possible) flip, a right hand has its thumb at +x.
    flip = (thumb_x > 0) != want_right;
  } else if (std::abs(palmar_y) < 3.0) {
    note("the palm side (and so left or right) is uncertain: the thumb lies nearly in the palm plane and the "
         "fingers are straight; pass --hand left|right if it is wrong");
  }
  if (flip && frame == FrameChoice::Auto) {
    // Rotate 180 degrees about z: y (and x) flip; the Hand boundary mirrors.
    *to_frame = glm::dmat4(glm::dvec4(-1, 0, 0, 0), glm::dvec4(0, -1, 0, 0), glm::dvec4(0, 0, 1, 0), glm::dvec4(0, 0, 0, 1)) *
                *to_frame;
    *centroid = dvec3(-centroid->x, -centroid->y, centroid->z);
    *origin = dvec3(-origin->x, -origin->y, origin->z);
    ParallelFor(framed.size() / 3, threads, [&](size_t b, size_t e, unsigned) {
      for (size_t i = b; i < e; ++i) {
        framed[3 * i] = -framed[3 * i];
        framed[3 * i + 1] = -framed[3 * i + 1];
      }
    });
    for (dvec3& b : *bases) b = dvec3(-b.x, -b.y, b.z);
    if (tip_points) {
      for (dvec3& t : *tip_points) t = dvec3(-t.x, -t.y, t.z);
    }
    if (more_points) {
      for (dvec3& t : *more_points) t = dvec3(-t.x, -t.y, t.z);
    }
    // Both keys (x, and the angle about the origin) change sign: the boundary runs backwards
    // over the negated range.
    std::tie(boundary->key_min, boundary->key_max) = std::make_pair(-boundary->key_max, -boundary->key_min);
    std::reverse(boundary->envelope.begin(), boundary->envelope.end());
    std::reverse(boundary->envelope_vertex.begin(), boundary->envelope_vertex.end());
    *right = P(tips[0]).x > P(tips[2]).x;
  } else if (frame == FrameChoice::Paper) {
    // The frame is the user's: only the hand is decided. Palmar -y is the paper convention here.
    *right = (thumb_x > 0) != flip;
  } else {
    *right = thumb_x > 0;
  }
  if (hand) *right = *hand == Handedness::Right;
}

}  // namespace handrig::stages
