// The macro layer that lets one header declare a pass's push constants for both its shader and
// its C++ pass (shaders/*_push.h; GLSL includes them through GL_GOOGLE_include_directive, C++
// as "shaders/<name>_push.h"). In GLSL a block is `layout(push_constant) uniform <Name> {...} pc`
// (std430 rules); in C++ the struct handrig::gpu::<Name>, whose size the pass static_asserts.
// The types both sides name: uint, int, float, vec4 (glm::vec4), uint arrays and the structs of
// these headers. vec4s go first or at offsets that are multiples of 16 (std430 aligns them to
// 16 bytes, C++ to 4). vec3 is left out on purpose: std430 aligns it to 16 and glm::vec3 to 4.
#ifndef HANDRIG_PUSH_LAYOUT_H
#define HANDRIG_PUSH_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>

#include <glm/glm.hpp>

namespace handrig::gpu {
using uint = std::uint32_t;
using vec4 = glm::vec4;
}  // namespace handrig::gpu
#define HANDRIG_GPU_BEGIN namespace handrig::gpu {
#define HANDRIG_GPU_END }
#define HANDRIG_PUSH_BEGIN(Name) namespace handrig::gpu { struct Name {
#define HANDRIG_PUSH_END }; }
#else
#define HANDRIG_GPU_BEGIN
#define HANDRIG_GPU_END
#define HANDRIG_PUSH_BEGIN(Name) layout(push_constant) uniform Name {
#define HANDRIG_PUSH_END } pc;
#endif

#endif
