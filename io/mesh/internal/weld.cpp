#include "io/mesh/internal/weld.h"

#include <algorithm>
#include <bit>

#include "core/huge_pages.h"

namespace handrig::io::internal {

PositionWelder::PositionWelder(std::vector<float>& positions, size_t expected_corners) : positions_(positions) {
  // Closed meshes have about one vertex per six corners: that many at load <= 0.75.
  Allocate(std::bit_ceil(std::max<size_t>(64, expected_corners / 6 * 4 / 3)));
  count_ = 0;
}

void PositionWelder::Allocate(size_t capacity) {
  slots_ = {};
  ResizeHuge(slots_, capacity);
  std::fill(slots_.begin(), slots_.end(), Slot{0, 0, 0, kEmpty});
  mask_ = capacity - 1;
}

uint32_t PositionWelder::Add(const float* xyz) {
  const Bits k = Key(xyz);
  size_t slot = Hash(k) & mask_;
  while (true) {
    const Slot& s = slots_[slot];
    if (s.id == kEmpty) break;
    if (s.x == k.x && s.y == k.y && s.z == k.z) return s.id;
    slot = (slot + 1) & mask_;
  }
  const uint32_t id = static_cast<uint32_t>(count_++);
  slots_[slot] = Slot{k.x, k.y, k.z, id};
  ReserveMore(positions_, 3);
  positions_.insert(positions_.end(), xyz, xyz + 3);
  if (count_ * 4 > slots_.size() * 3) Grow();
  return id;
}

void PositionWelder::Grow() {
  std::vector<Slot> old = std::move(slots_);
  Allocate(old.size() * 2);
  for (const Slot& s : old) {
    if (s.id == kEmpty) continue;
    size_t slot = Hash({s.x, s.y, s.z}) & mask_;
    while (slots_[slot].id != kEmpty) slot = (slot + 1) & mask_;
    slots_[slot] = s;
  }
}

}  // namespace handrig::io::internal
