// The C ABI that Blender's glTF add-on (io_scene_gltf2, Blender 3.x) loads with ctypes as
// libextern_draco.so to import KHR_draco_mesh_compression primitives. Debian packages the add-on
// but not this library, so handrig builds its own over Debian's libdraco. The signatures are the
// add-on's argtypes/restype (blender/imp/gltf2_io_draco_compression_extension.py); every call
// accepts a null or not-yet-decoded decoder and fails (false/0) instead of crashing.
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

#ifdef __cplusplus
}
#endif
