// The web of two fingers in contact. Where neighbouring fingers touch (fused in the scan: an
// adducted hand, a thumb laid along the index), their components of the Hand norm merge at the
// contact, not at the web; the web is then the proximal end of the slot between them. The plane
// that bisects the two fingers cuts, from the contact down: the contact's section, a gap (the
// slot, air), then the palm, whose most distal point in that plane is the web.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "compute/landmark_stages/stage_common.h"

namespace handrig::stages {

struct ContactWebQuery {
  std::array<uint32_t, 5> tips{};  // tip vertices (any order; they split the distal parts)
  int a = 0, b = 1;                // the two fingers, indices into tips
  uint32_t contact = 0;            // the saddle where their Hand-norm components merge
  dvec3 origin{0.0};               // Hand-norm origin: the fingers' distal axes start towards it
  double hand_scale_mm = 190;      // the hand's size (the largest Hand norm): reach and widths scale with it
  double band_mm = 0.5;            // half-width of the section band about the bisecting plane (about an edge)
  bool across_points = false;      // the direction across the fingers from across_from to across_to, not from tip a to tip b
  dvec3 across_from{0.0}, across_to{0.0};  // (finger a's side, finger b's side) where across_points
};

// The web vertex below the contact, or UINT32_MAX where the section shows no slot (the fingers
// are fused down to the palm, or they do not touch: the saddle is their web).
uint32_t WebBelowContact(std::span<const float> framed, const ContactWebQuery& query);

}  // namespace handrig::stages

namespace handrig::stages {

// The free part of a finger that touches a neighbour: the vertices connected to `tip` through
// vertices whose Hand norm exceeds `level` (the contact's), within `radius_mm` of the tip. Empty
// when that part reaches another of `other_tips` (it is not the finger's alone). Sorted.
std::vector<uint32_t> FreePartAbove(std::span<const float> framed, std::span<const uint32_t> indices,
                                    std::span<const float> norms, uint32_t tip, float level, double radius_mm,
                                    std::span<const uint32_t> other_tips);

}  // namespace handrig::stages
