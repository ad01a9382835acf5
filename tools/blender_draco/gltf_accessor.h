// What the decoder and the encoder both read from a glTF accessor: its component type codes and
// how many components its type has.
#pragma once

#include <cstddef>
#include <string_view>

namespace handrig::blender_draco {

// glTF accessor component types.
constexpr size_t kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123, kUnsignedInt = 5125,
                 kFloat = 5126;

// Components of an accessor type ("SCALAR" .. "MAT4"); 0 for an unknown one.
inline int ComponentsOf(std::string_view type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

}  // namespace handrig::blender_draco
