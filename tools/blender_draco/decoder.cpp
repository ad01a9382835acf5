// libextern_draco.so for Blender's glTF add-on (extern_draco.h), over Debian's libdraco: the
// decoder calls (import).
#include "tools/blender_draco/extern_draco.h"
#include "tools/blender_draco/gltf_accessor.h"

#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <vector>

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>

namespace {

using namespace handrig::blender_draco;

struct Decoder {
  std::unique_ptr<draco::Mesh> mesh;
  std::vector<uint8_t> indices;                        // decoderReadIndices' output
  std::map<uint32_t, std::vector<uint8_t>> attributes;  // decoderReadAttribute's, by unique id
};

Decoder* Get(void* d) { return static_cast<Decoder*>(d); }

// Every point's value, converted by Draco (and zero-filled past the attribute's own components).
template <typename T>
bool ConvertAll(const draco::Mesh& mesh, const draco::PointAttribute& att, int components, std::vector<uint8_t>& out) {
  const size_t n = mesh.num_points();
  out.assign(n * components * sizeof(T), 0);
  T* values = reinterpret_cast<T*>(out.data());
  for (draco::PointIndex p(0); p < mesh.num_points(); ++p) {
    const draco::AttributeValueIndex v = att.mapped_index(p);
    if (v.value() >= att.size()) return false;
    if (!att.ConvertValue<T>(v, static_cast<int8_t>(components), values + size_t(p.value()) * components)) return false;
  }
  return true;
}

template <typename T>
bool ConvertIndices(const draco::Mesh& mesh, std::vector<uint8_t>& out) {
  out.assign(size_t(mesh.num_faces()) * 3 * sizeof(T), 0);
  T* values = reinterpret_cast<T*>(out.data());
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const uint32_t i = mesh.face(f)[c].value();
      if (i >= mesh.num_points() || i > std::numeric_limits<T>::max()) return false;
      values[size_t(f.value()) * 3 + c] = static_cast<T>(i);
    }
  }
  return true;
}

}  // namespace

extern "C" {

void* decoderCreate(void) { return new (std::nothrow) Decoder; }

void decoderRelease(void* decoder) { delete Get(decoder); }

bool decoderDecode(void* decoder, const void* data, size_t byte_length) {
  Decoder* d = Get(decoder);
  if (!d || !data) return false;
  try {
    d->mesh.reset();
    d->indices.clear();
    d->attributes.clear();
    draco::DecoderBuffer buffer;
    buffer.Init(static_cast<const char*>(data), byte_length);
    draco::Decoder draco_decoder;
    auto decoded = draco_decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok() || !decoded.value()) return false;
    d->mesh = std::move(decoded).value();
    return true;
  } catch (...) {  // bad_alloc on a stream that claims huge counts: no exception crosses into ctypes
    d->mesh.reset();
    return false;
  }
}

uint32_t decoderGetVertexCount(void* decoder) {
  const Decoder* d = Get(decoder);
  return d && d->mesh ? d->mesh->num_points() : 0;
}

uint32_t decoderGetIndexCount(void* decoder) {
  const Decoder* d = Get(decoder);
  if (!d || !d->mesh || d->mesh->num_faces() > std::numeric_limits<uint32_t>::max() / 3) return 0;
  return d->mesh->num_faces() * 3;
}

bool decoderAttributeIsNormalized(void* decoder, uint32_t unique_id) {
  const Decoder* d = Get(decoder);
  const draco::PointAttribute* att = d && d->mesh ? d->mesh->GetAttributeByUniqueId(unique_id) : nullptr;
  return att && att->normalized();
}

bool decoderReadAttribute(void* decoder, uint32_t unique_id, size_t component_type, const char* data_type) {
  Decoder* d = Get(decoder);
  if (!d || !d->mesh || !data_type) return false;
  const draco::PointAttribute* att = d->mesh->GetAttributeByUniqueId(unique_id);
  const int components = ComponentsOf(data_type);
  if (!att || components == 0) return false;
  try {
    std::vector<uint8_t>& out = d->attributes[unique_id];
    bool ok = false;
    switch (component_type) {
      case kByte: ok = ConvertAll<int8_t>(*d->mesh, *att, components, out); break;
      case kUnsignedByte: ok = ConvertAll<uint8_t>(*d->mesh, *att, components, out); break;
      case kShort: ok = ConvertAll<int16_t>(*d->mesh, *att, components, out); break;
      case kUnsignedShort: ok = ConvertAll<uint16_t>(*d->mesh, *att, components, out); break;
      case kUnsignedInt: ok = ConvertAll<uint32_t>(*d->mesh, *att, components, out); break;
      case kFloat: ok = ConvertAll<float>(*d->mesh, *att, components, out); break;
      default: break;
    }
    if (!ok) d->attributes.erase(unique_id);
    return ok;
  } catch (...) {
    d->attributes.erase(unique_id);
    return false;
  }
}

size_t decoderGetAttributeByteLength(void* decoder, uint32_t unique_id) {
  const Decoder* d = Get(decoder);
  if (!d) return 0;
  const auto it = d->attributes.find(unique_id);
  return it == d->attributes.end() ? 0 : it->second.size();
}

void decoderCopyAttribute(void* decoder, uint32_t unique_id, void* out) {
  const Decoder* d = Get(decoder);
  if (!d || !out) return;
  const auto it = d->attributes.find(unique_id);
  if (it != d->attributes.end() && !it->second.empty()) std::memcpy(out, it->second.data(), it->second.size());
}

bool decoderReadIndices(void* decoder, size_t component_type) {
  Decoder* d = Get(decoder);
  if (!d || !d->mesh) return false;
  try {
    bool ok = false;
    switch (component_type) {
      case kUnsignedByte: ok = ConvertIndices<uint8_t>(*d->mesh, d->indices); break;
      case kUnsignedShort: ok = ConvertIndices<uint16_t>(*d->mesh, d->indices); break;
      case kUnsignedInt: ok = ConvertIndices<uint32_t>(*d->mesh, d->indices); break;
      default: break;
    }
    if (!ok) d->indices.clear();
    return ok;
  } catch (...) {
    d->indices.clear();
    return false;
  }
}

size_t decoderGetIndicesByteLength(void* decoder) {
  const Decoder* d = Get(decoder);
  return d ? d->indices.size() : 0;
}

void decoderCopyIndices(void* decoder, void* out) {
  const Decoder* d = Get(decoder);
  if (d && out && !d->indices.empty()) std::memcpy(out, d->indices.data(), d->indices.size());
}

}  // extern "C"
