// libextern_draco.so for Blender's glTF add-on (extern_draco.h), over Debian's libdraco: the
// encoder calls (export with Draco).
#include "tools/blender_draco/extern_draco.h"
#include "tools/blender_draco/gltf_accessor.h"

#include <cstring>
#include <memory>
#include <string_view>
#include <vector>

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

namespace {

using namespace handrig::blender_draco;

struct Encoder {
  draco::Mesh mesh;
  std::vector<uint32_t> indices;
  int speed = 3;  // 10 - compression level (the add-on's default level 7)
  int bits[5] = {14, 10, 12, 10, 12};  // position, normal, texcoord, color, generic
  bool refused = false;  // an attribute or the indices were refused: encoderEncode fails
  draco::EncoderBuffer out;
  uint32_t encoded_points = 0, encoded_indices = 0;
};

Encoder* Get(void* e) { return static_cast<Encoder*>(e); }

draco::DataType DracoType(size_t component_type) {
  switch (component_type) {
    case kByte: return draco::DT_INT8;
    case kUnsignedByte: return draco::DT_UINT8;
    case kShort: return draco::DT_INT16;
    case kUnsignedShort: return draco::DT_UINT16;
    case kUnsignedInt: return draco::DT_UINT32;
    case kFloat: return draco::DT_FLOAT32;
    default: return draco::DT_INVALID;
  }
}

// The glTF attribute's Draco kind and the quantisation slot it takes (-1: none).
draco::GeometryAttribute::Type KindOf(std::string_view name, int& slot) {
  if (name == "POSITION") return slot = 0, draco::GeometryAttribute::POSITION;
  if (name == "NORMAL") return slot = 1, draco::GeometryAttribute::NORMAL;
  if (name.rfind("TEXCOORD_", 0) == 0) return slot = 2, draco::GeometryAttribute::TEX_COORD;
  if (name.rfind("COLOR_", 0) == 0) return slot = 3, draco::GeometryAttribute::COLOR;
  slot = 4;  // TANGENT, JOINTS_n, WEIGHTS_n, custom: generic, as glTF's Draco encoders store them
  return draco::GeometryAttribute::GENERIC;
}

}  // namespace

extern "C" {

void* encoderCreate(uint32_t vertex_count) {
  Encoder* e = new (std::nothrow) Encoder;
  if (e) e->mesh.set_num_points(vertex_count);
  return e;
}

void encoderRelease(void* encoder) { delete Get(encoder); }

void encoderSetCompressionLevel(void* encoder, uint32_t level) {
  if (Encoder* e = Get(encoder)) e->speed = 10 - static_cast<int>(level > 10 ? 10 : level);
}

void encoderSetQuantizationBits(void* encoder, uint32_t position, uint32_t normal, uint32_t texcoord, uint32_t color,
                                uint32_t generic) {
  Encoder* e = Get(encoder);
  if (!e) return;
  const uint32_t bits[5] = {position, normal, texcoord, color, generic};
  for (int i = 0; i < 5; ++i) e->bits[i] = bits[i] > 30 ? 30 : static_cast<int>(bits[i]);
}

void encoderSetIndices(void* encoder, size_t component_type, uint32_t count, const void* data) {
  Encoder* e = Get(encoder);
  if (!e) return;
  const size_t size = component_type == kUnsignedByte    ? 1
                      : component_type == kUnsignedShort ? 2
                      : component_type == kUnsignedInt   ? 4
                                                         : 0;
  if (size == 0 || (count > 0 && !data) || count % 3 != 0) {
    e->refused = true;
    return;
  }
  try {
    e->indices.resize(count);
    const auto* bytes = static_cast<const uint8_t*>(data);
    for (uint32_t i = 0; i < count; ++i) {
      uint32_t v = 0;
      if (size == 1) v = bytes[i];
      if (size == 2) { uint16_t s; std::memcpy(&s, bytes + 2 * size_t(i), 2); v = s; }
      if (size == 4) std::memcpy(&v, bytes + 4 * size_t(i), 4);
      e->indices[i] = v;
    }
  } catch (...) {
    e->refused = true;
  }
}

uint32_t encoderSetAttribute(void* encoder, const char* name, size_t component_type, const char* data_type,
                             const void* data) {
  Encoder* e = Get(encoder);
  if (!e) return ~0u;
  const int components = data_type ? ComponentsOf(data_type) : 0;
  const draco::DataType dt = DracoType(component_type);
  if (!name || !data || components == 0 || dt == draco::DT_INVALID) {
    e->refused = true;
    return ~0u;
  }
  try {
    int slot = -1;
    draco::GeometryAttribute ga;
    ga.Init(KindOf(name, slot), nullptr, static_cast<uint8_t>(components), dt, false,
            draco::DataTypeLength(dt) * components, 0);
    auto att = std::make_unique<draco::PointAttribute>(ga);
    att->SetIdentityMapping();
    att->Reset(e->mesh.num_points());
    att->buffer()->Write(0, data, size_t(draco::DataTypeLength(dt)) * components * e->mesh.num_points());
    const int id = e->mesh.AddAttribute(std::move(att));
    return e->mesh.attribute(id)->unique_id();
  } catch (...) {
    e->refused = true;
    return ~0u;
  }
}

bool encoderEncode(void* encoder, uint8_t preserve_triangle_order) {
  Encoder* e = Get(encoder);
  if (!e) return false;
  e->out.Clear();
  e->encoded_points = e->encoded_indices = 0;
  if (e->refused || e->indices.empty() || !e->mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION)) return false;
  try {
    for (uint32_t v : e->indices) {
      if (v >= e->mesh.num_points()) return false;
    }
    // Faces are set once, here: encoderSetIndices may come before or after the attributes.
    draco::Mesh& mesh = e->mesh;
    mesh.SetNumFaces(0);
    for (size_t i = 0; i < e->indices.size(); i += 3) {
      mesh.AddFace({draco::PointIndex(e->indices[i]), draco::PointIndex(e->indices[i + 1]),
                    draco::PointIndex(e->indices[i + 2])});
    }
    draco::ExpertEncoder draco_encoder(mesh);
    draco_encoder.SetTrackEncodedProperties(true);
    draco_encoder.SetSpeedOptions(e->speed, e->speed);
    draco_encoder.SetEncodingMethod(preserve_triangle_order ? draco::MESH_SEQUENTIAL_ENCODING
                                                            : draco::MESH_EDGEBREAKER_ENCODING);
    for (int a = 0; a < mesh.num_attributes(); ++a) {
      const draco::PointAttribute* att = mesh.attribute(a);
      int slot = -1;
      switch (att->attribute_type()) {
        case draco::GeometryAttribute::POSITION: slot = 0; break;
        case draco::GeometryAttribute::NORMAL: slot = 1; break;
        case draco::GeometryAttribute::TEX_COORD: slot = 2; break;
        case draco::GeometryAttribute::COLOR: slot = 3; break;
        default: slot = 4; break;
      }
      // Only floats are quantised: integers (JOINTS_0, normalised colours) stay exact.
      if (att->data_type() == draco::DT_FLOAT32 && e->bits[slot] > 0) draco_encoder.SetAttributeQuantization(a, e->bits[slot]);
    }
    if (!draco_encoder.EncodeToBuffer(&e->out).ok()) {
      e->out.Clear();
      return false;
    }
    e->encoded_points = static_cast<uint32_t>(draco_encoder.num_encoded_points());
    e->encoded_indices = static_cast<uint32_t>(draco_encoder.num_encoded_faces() * 3);
    return true;
  } catch (...) {
    e->out.Clear();
    return false;
  }
}

uint32_t encoderGetEncodedVertexCount(void* encoder) {
  const Encoder* e = Get(encoder);
  return e ? e->encoded_points : 0;
}

uint32_t encoderGetEncodedIndexCount(void* encoder) {
  const Encoder* e = Get(encoder);
  return e ? e->encoded_indices : 0;
}

uint64_t encoderGetByteLength(void* encoder) {
  const Encoder* e = Get(encoder);
  return e ? e->out.size() : 0;
}

void encoderCopy(void* encoder, void* out) {
  const Encoder* e = Get(encoder);
  if (e && out && e->out.size() > 0) std::memcpy(out, e->out.data(), e->out.size());
}

}  // extern "C"
