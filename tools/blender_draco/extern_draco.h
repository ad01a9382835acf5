// The C ABI that Blender's glTF add-on (io_scene_gltf2, Blender 3.x) loads with ctypes as
// libextern_draco.so to import (and export) KHR_draco_mesh_compression primitives. Debian packages the add-on
// but not this library, so handrig builds its own over Debian's libdraco. The signatures are the
// add-on's argtypes/restype (blender/imp/ and io/exp/gltf2_io_draco_compression_extension.py);
// every call accepts a null or not-yet-decoded decoder (encoder) and fails (false/0) instead of
// crashing.
#pragma once

#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__)
#define HANDRIG_EXTERN_DRACO_API __attribute__((visibility("default")))
#else
#define HANDRIG_EXTERN_DRACO_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

// A decoder holds one decoded mesh and the buffers read from it.
HANDRIG_EXTERN_DRACO_API void* decoderCreate(void);
HANDRIG_EXTERN_DRACO_API void decoderRelease(void* decoder);
// Decodes a Draco mesh stream (the extension's buffer view); false on any bad input.
HANDRIG_EXTERN_DRACO_API bool decoderDecode(void* decoder, const void* data, size_t byte_length);
HANDRIG_EXTERN_DRACO_API uint32_t decoderGetVertexCount(void* decoder);
HANDRIG_EXTERN_DRACO_API uint32_t decoderGetIndexCount(void* decoder);
HANDRIG_EXTERN_DRACO_API bool decoderAttributeIsNormalized(void* decoder, uint32_t unique_id);
// Converts the attribute with Draco unique id `unique_id` to the accessor's glTF component type
// (5120..5126) and type ("SCALAR", "VEC2".."VEC4", "MAT2".."MAT4"), one value per vertex.
HANDRIG_EXTERN_DRACO_API bool decoderReadAttribute(void* decoder, uint32_t unique_id, size_t component_type,
                                                   const char* data_type);
HANDRIG_EXTERN_DRACO_API size_t decoderGetAttributeByteLength(void* decoder, uint32_t unique_id);
// Copies what decoderReadAttribute produced (decoderGetAttributeByteLength bytes) to `out`.
HANDRIG_EXTERN_DRACO_API void decoderCopyAttribute(void* decoder, uint32_t unique_id, void* out);
// Converts the triangles' indices to an unsigned glTF component type (5121, 5123, 5125); false
// where one does not fit it.
HANDRIG_EXTERN_DRACO_API bool decoderReadIndices(void* decoder, size_t component_type);
HANDRIG_EXTERN_DRACO_API size_t decoderGetIndicesByteLength(void* decoder);
HANDRIG_EXTERN_DRACO_API void decoderCopyIndices(void* decoder, void* out);

// The encoder (Blender's export with Draco). An encoder holds one mesh of `vertex_count` points.
HANDRIG_EXTERN_DRACO_API void* encoderCreate(uint32_t vertex_count);
HANDRIG_EXTERN_DRACO_API void encoderRelease(void* encoder);
// 0 (fastest) .. 10 (smallest).
HANDRIG_EXTERN_DRACO_API void encoderSetCompressionLevel(void* encoder, uint32_t level);
// Quantisation bits of float attributes by kind (0: not quantised).
HANDRIG_EXTERN_DRACO_API void encoderSetQuantizationBits(void* encoder, uint32_t position, uint32_t normal,
                                                         uint32_t texcoord, uint32_t color, uint32_t generic);
// `count` indices of glTF component type 5121/5123/5125 at `data`, three per triangle.
HANDRIG_EXTERN_DRACO_API void encoderSetIndices(void* encoder, size_t component_type, uint32_t count, const void* data);
// A glTF attribute (name such as "POSITION", "NORMAL", "TEXCOORD_0", "JOINTS_0"), one value per
// vertex; returns its Draco unique id for the extension's `attributes` map (~0u: refused, and
// the encode then fails).
HANDRIG_EXTERN_DRACO_API uint32_t encoderSetAttribute(void* encoder, const char* name, size_t component_type,
                                                      const char* data_type, const void* data);
// Encodes (sequentially, keeping the triangles' order, where asked); false on inconsistent input.
HANDRIG_EXTERN_DRACO_API bool encoderEncode(void* encoder, uint8_t preserve_triangle_order);
HANDRIG_EXTERN_DRACO_API uint32_t encoderGetEncodedVertexCount(void* encoder);
HANDRIG_EXTERN_DRACO_API uint32_t encoderGetEncodedIndexCount(void* encoder);
HANDRIG_EXTERN_DRACO_API uint64_t encoderGetByteLength(void* encoder);
HANDRIG_EXTERN_DRACO_API void encoderCopy(void* encoder, void* out);

#ifdef __cplusplus
}
#endif
