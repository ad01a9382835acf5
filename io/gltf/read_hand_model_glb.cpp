// ReadHandModelGlb: .glb -> checked container and JSON -> Draco mesh decoder or plain accessors
// -> HandModel. Every index, length and count in the file is checked against what is really
// there before it is used; nothing from the file is trusted.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <draco/attributes/point_attribute.h>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "core/hand_joints.h"
#include "io/gltf/draco_stream.h"
#include "io/gltf/glb_container.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/vertex_normals.h"

namespace handrig::io {
namespace {

using nlohmann::json;

constexpr int kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;
constexpr size_t kMaxJsonDepth = 64;         // deeper nesting is refused before parsing (no stack exhaustion)
constexpr uint64_t kMaxElements = 1u << 28;  // per accessor: far above any hand scan, far below overflow
// Counts a hand model never comes near (handrig writes 27 nodes and one primitive): a file
// that lists more is refused before any work per item, so work follows the file's size.
constexpr size_t kMaxNodes = 4096;
constexpr size_t kMaxPrimitives = 64;
constexpr size_t kMaxRepeats = 8;  // merged vertices per distinct decoded vertex (shared attributes)
// Values, not only structure: a node further than this from its parent, or scaled to (near)
// nothing or beyond reason, is not a hand's (metres; joints are millimetres to decimetres apart).
constexpr double kMaxNodeTranslation = 10.0;
constexpr double kMinNodeScale = 1e-3, kMaxNodeScale = 1e3;

// A value from the file in a message: 1e+20, not 100000000000000000000.000000.
std::string Num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

int ComponentSize(int component_type) {
  switch (component_type) {
    case 5120:
    case kUnsignedByte: return 1;
    case 5122:
    case kUnsignedShort: return 2;
    case kUnsignedInt:
    case kFloat: return 4;
    default: return 0;
  }
}

int TypeComponents(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

// Deepest nesting of arrays/objects in a JSON text (strings and escapes skipped).
size_t JsonDepth(std::string_view text) {
  size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

const json* Find(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

struct Accessor {
  int64_t buffer_view = -1;  // -1: none
  uint64_t byte_offset = 0;
  int component_type = 0;
  int components = 0;
  std::string type;
  uint64_t count = 0;
  bool normalized = false;
};

struct BufferView {
  uint64_t offset = 0;  // into the BIN chunk
  uint64_t length = 0;
  uint64_t stride = 0;  // 0: tightly packed
};

// The pieces of one primitive, before merging.
struct PrimitiveData {
  std::vector<float> positions, normals, weights;
  std::vector<uint32_t> joints, indices;
};

class Reader {
 public:
  Reader(std::span<const uint8_t> bytes, const std::string& source, GlbFileInfo* info)
      : bytes_(bytes), source_(source), info_(info ? info : &local_info_) {}

  HandModel Read();

 private:
  [[noreturn]] void Fail(const std::string& why) const { throw ModelError(source_ + ": " + why); }

  // Typed access to the JSON, each failure naming the JSON path.
  const json& Array(const json& object, const char* key, const std::string& path) const;
  uint64_t Index(const json& value, size_t limit, const std::string& path, const char* what) const;
  std::optional<uint64_t> OptionalIndex(const json& object, const char* key, size_t limit, const std::string& path,
                                        const char* what) const;
  uint64_t Unsigned(const json& value, const std::string& path) const;
  std::vector<double> Numbers(const json& value, size_t count, const std::string& path) const;

  void ParseBuffersAndViews();
  Accessor ParseAccessor(uint64_t index, const std::string& user) const;
  // Reads a plain (non-Draco) accessor into doubles, normalising integers when it says so.
  std::vector<double> ReadAccessor(const Accessor& a, uint64_t index, const std::string& user);

  void ParseNodes();
  PrimitiveData ReadPrimitive(const json& primitive, const std::string& path);
  void ReadDracoPrimitive(const json& primitive, const json& extension, const std::string& path, PrimitiveData& out);
  void ReadPlainPrimitive(const json& primitive, const std::string& path, PrimitiveData& out);
  // The accessor (index, parsed) of the primitive's attribute `name`, its format checked; none
  // where the primitive lacks the attribute.
  std::optional<std::pair<uint64_t, Accessor>> AttributeAccessor(const json& attributes, const char* name,
                                                                 const std::string& user) const;
  void AddAttributeInfo(const std::string& name, const Accessor& a, long long draco_bytes, const std::string& group);
  // The distinct buffer views the primitives use together span no more than the BIN chunk
  // (views may be shared, but distinct views of the same bytes cannot multiply the work).
  void ClaimView(uint64_t view, const std::string& user);

  std::span<const uint8_t> bytes_;
  std::string source_;
  GlbFileInfo local_info_;
  GlbFileInfo* info_;
  GlbChunks chunks_;
  json gltf_;
  std::vector<BufferView> views_;
  std::vector<uint8_t> view_claimed_;  // views a primitive has used
  bool in_primitive_ = false;          // reading a primitive (not the skin's matrices)
  uint64_t claimed_bytes_ = 0;         // bytes of the claimed views
  const json* accessors_ = nullptr;
  size_t accessor_count_ = 0;
  // Nodes: parent (-1: none) and local matrix.
  std::vector<int64_t> parent_;
  std::vector<glm::dmat4> local_;
  std::vector<std::string> node_names_;
};

const json& Reader::Array(const json& object, const char* key, const std::string& path) const {
  const json* v = Find(object, key);
  if (!v) Fail(path + "." + key + " is missing");
  if (!v->is_array()) Fail(path + "." + key + " is not an array");
  return *v;
}

uint64_t Reader::Unsigned(const json& value, const std::string& path) const {
  if (!value.is_number_unsigned()) Fail(path + " must be a non-negative integer");
  return value.get<uint64_t>();
}

uint64_t Reader::Index(const json& value, size_t limit, const std::string& path, const char* what) const {
  const uint64_t i = Unsigned(value, path);
  if (i >= limit) {
    Fail(path + " = " + std::to_string(i) + " refers to a missing " + what + " (the file has " + std::to_string(limit) +
         ")");
  }
  return i;
}

std::optional<uint64_t> Reader::OptionalIndex(const json& object, const char* key, size_t limit,
                                              const std::string& path, const char* what) const {
  const json* v = Find(object, key);
  if (!v) return std::nullopt;
  return Index(*v, limit, path + "." + key, what);
}

std::vector<double> Reader::Numbers(const json& value, size_t count, const std::string& path) const {
  if (!value.is_array() || value.size() != count)
    Fail(path + " must be an array of " + std::to_string(count) + " numbers");
  std::vector<double> out;
  out.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    if (!value[i].is_number()) Fail(path + "[" + std::to_string(i) + "] is not a number");
    const double d = value[i].get<double>();
    if (!std::isfinite(d)) Fail(path + "[" + std::to_string(i) + "] is not finite");
    out.push_back(d);
  }
  return out;
}

void Reader::ParseBuffersAndViews() {
  std::vector<uint64_t> buffer_lengths;
  if (const json* buffers = Find(gltf_, "buffers")) {
    if (!buffers->is_array()) Fail("buffers is not an array");
    for (size_t i = 0; i < buffers->size(); ++i) {
      const json& b = (*buffers)[i];
      const std::string path = "buffers[" + std::to_string(i) + "]";
      if (!b.is_object()) Fail(path + " is not an object");
      if (Find(b, "uri"))
        Fail(path + " has a uri: external and data-URI buffers are not supported, only the GLB's BIN chunk");
      if (i != 0)
        Fail(path + ": a .glb has a single buffer (its BIN chunk), this file declares " +
             std::to_string(buffers->size()));
      const json* length = Find(b, "byteLength");
      if (!length) Fail(path + ".byteLength is missing");
      const uint64_t n = Unsigned(*length, path + ".byteLength");
      if (!chunks_.has_bin) Fail(path + " has no BIN chunk to refer to");
      if (n > chunks_.bin.size()) {
        Fail(path + ".byteLength = " + std::to_string(n) + " but the BIN chunk has only " +
             std::to_string(chunks_.bin.size()) + " bytes");
      }
      buffer_lengths.push_back(n);
    }
  }
  if (const json* views = Find(gltf_, "bufferViews")) {
    if (!views->is_array()) Fail("bufferViews is not an array");
    for (size_t i = 0; i < views->size(); ++i) {
      const json& v = (*views)[i];
      const std::string path = "bufferViews[" + std::to_string(i) + "]";
      if (!v.is_object()) Fail(path + " is not an object");
      const json* buffer = Find(v, "buffer");
      if (!buffer) Fail(path + ".buffer is missing");
      const uint64_t b = Index(*buffer, buffer_lengths.size(), path + ".buffer", "buffer");
      BufferView view;
      if (const json* o = Find(v, "byteOffset")) view.offset = Unsigned(*o, path + ".byteOffset");
      const json* length = Find(v, "byteLength");
      if (!length) Fail(path + ".byteLength is missing");
      view.length = Unsigned(*length, path + ".byteLength");
      if (const json* s = Find(v, "byteStride")) {
        view.stride = Unsigned(*s, path + ".byteStride");
        if (view.stride < 4 || view.stride > 252 || view.stride % 4 != 0) {
          Fail(path + ".byteStride = " + std::to_string(view.stride) + " (must be 4..252 and a multiple of 4)");
        }
      }
      if (view.offset > buffer_lengths[b] || view.length > buffer_lengths[b] - view.offset) {
        Fail(path + " spans bytes " + std::to_string(view.offset) + ".." + std::to_string(view.offset + view.length) +
             " but buffer " + std::to_string(b) + " has " + std::to_string(buffer_lengths[b]));
      }
      views_.push_back(view);
    }
  }
  view_claimed_.assign(views_.size(), 0);
  if (const json* accessors = Find(gltf_, "accessors")) {
    if (!accessors->is_array()) Fail("accessors is not an array");
    accessors_ = accessors;
    accessor_count_ = accessors->size();
  }
}

void Reader::ClaimView(uint64_t view, const std::string& user) {
  if (!in_primitive_ || view_claimed_[view]) return;
  view_claimed_[view] = 1;
  claimed_bytes_ += views_[view].length;
  if (claimed_bytes_ > chunks_.bin.size()) {
    Fail(user + ": the primitives' buffer views overlap (" + std::to_string(claimed_bytes_) +
         " bytes claimed of a " + std::to_string(chunks_.bin.size()) + "-byte BIN chunk)");
  }
}

Accessor Reader::ParseAccessor(uint64_t index, const std::string& user) const {
  const std::string path = "accessors[" + std::to_string(index) + "] (" + user + ")";
  const json& v = (*accessors_)[index];  // index < accessor_count_, checked by the caller
  if (!v.is_object()) Fail(path + " is not an object");
  Accessor a;
  if (auto view = OptionalIndex(v, "bufferView", views_.size(), path, "buffer view")) a.buffer_view = int64_t(*view);
  if (const json* o = Find(v, "byteOffset")) a.byte_offset = Unsigned(*o, path + ".byteOffset");
  const json* ct = Find(v, "componentType");
  if (!ct) Fail(path + ".componentType is missing");
  a.component_type = int(std::min<uint64_t>(Unsigned(*ct, path + ".componentType"), 1u << 20));
  if (ComponentSize(a.component_type) == 0)
    Fail(path + ".componentType " + std::to_string(a.component_type) + " is not a glTF component type");
  const json* type = Find(v, "type");
  if (!type || !type->is_string()) Fail(path + ".type is missing or not a string");
  a.type = type->get<std::string>();
  a.components = TypeComponents(a.type);
  if (a.components == 0) Fail(path + ".type '" + a.type + "' is not a glTF accessor type");
  const json* count = Find(v, "count");
  if (!count) Fail(path + ".count is missing");
  a.count = Unsigned(*count, path + ".count");
  if (a.count == 0 || a.count > kMaxElements)
    Fail(path + ".count = " + std::to_string(a.count) + " is out of range 1.." + std::to_string(kMaxElements));
  if (const json* n = Find(v, "normalized")) {
    if (!n->is_boolean()) Fail(path + ".normalized is not a boolean");
    a.normalized = n->get<bool>();
  }
  if (Find(v, "sparse")) Fail(path + " is sparse: sparse accessors are not supported");
  return a;
}

std::vector<double> Reader::ReadAccessor(const Accessor& a, uint64_t index, const std::string& user) {
  const std::string path = "accessors[" + std::to_string(index) + "] (" + user + ")";
  if (a.buffer_view < 0) Fail(path + " has no bufferView (and the primitive is not Draco-compressed)");
  ClaimView(uint64_t(a.buffer_view), path);
  const BufferView& view = views_[a.buffer_view];
  const uint64_t element = uint64_t(ComponentSize(a.component_type)) * a.components;
  const uint64_t stride = view.stride ? view.stride : element;
  if (stride < element)
    Fail(path + ": bufferView stride " + std::to_string(stride) + " is smaller than an element (" +
         std::to_string(element) + " bytes)");
  // count <= 2^28 and stride <= 252 keep this far from overflow.
  const uint64_t needed = a.byte_offset + stride * (a.count - 1) + element;
  if (a.byte_offset > view.length || needed > view.length) {
    Fail(path + " needs " + std::to_string(needed) + " bytes of bufferView " + std::to_string(a.buffer_view) +
         " which has " + std::to_string(view.length) + " (accessor out of range)");
  }
  const uint8_t* base = chunks_.bin.data() + view.offset + a.byte_offset;
  std::vector<double> out(a.count * a.components);
  const int size = ComponentSize(a.component_type);
  for (uint64_t e = 0; e < a.count; ++e) {
    const uint8_t* p = base + e * stride;
    for (int c = 0; c < a.components; ++c, p += size) {
      double value;
      switch (a.component_type) {
        case 5120: {
          int8_t x;
          std::memcpy(&x, p, 1);
          value = a.normalized ? std::max(x / 127.0, -1.0) : x;
          break;
        }
        case kUnsignedByte: value = a.normalized ? *p / 255.0 : *p; break;
        case 5122: {
          int16_t x;
          std::memcpy(&x, p, 2);
          value = a.normalized ? std::max(x / 32767.0, -1.0) : x;
          break;
        }
        case kUnsignedShort: {
          uint16_t x;
          std::memcpy(&x, p, 2);
          value = a.normalized ? x / 65535.0 : x;
          break;
        }
        case kUnsignedInt: {
          uint32_t x;
          std::memcpy(&x, p, 4);
          value = x;
          break;
        }
        default: {
          float x;
          std::memcpy(&x, p, 4);
          value = x;
          break;
        }
      }
      out[e * a.components + c] = value;
    }
  }
  return out;
}

void Reader::ParseNodes() {
  const json* nodes = Find(gltf_, "nodes");
  if (!nodes || !nodes->is_array() || nodes->empty()) Fail("no nodes (so no skinned mesh)");
  const size_t n = nodes->size();
  if (n > kMaxNodes) Fail("nodes: " + std::to_string(n) + " nodes, more than a hand model's " + std::to_string(kMaxNodes));
  parent_.assign(n, -1);
  local_.assign(n, glm::dmat4(1.0));
  node_names_.assign(n, "");
  for (size_t i = 0; i < n; ++i) {
    const json& node = (*nodes)[i];
    const std::string path = "nodes[" + std::to_string(i) + "]";
    if (!node.is_object()) Fail(path + " is not an object");
    if (const json* name = Find(node, "name")) {
      if (!name->is_string()) Fail(path + ".name is not a string");
      node_names_[i] = name->get<std::string>();
    }
    if (const json* children = Find(node, "children")) {
      if (!children->is_array()) Fail(path + ".children is not an array");
      for (size_t c = 0; c < children->size(); ++c) {
        const uint64_t child = Index((*children)[c], n, path + ".children[" + std::to_string(c) + "]", "node");
        if (child == i) Fail(path + " is its own child");
        if (parent_[child] >= 0) {
          Fail("node " + std::to_string(child) + " is a child of both node " + std::to_string(parent_[child]) +
               " and node " + std::to_string(i) + " (glTF nodes form a tree)");
        }
        parent_[child] = int64_t(i);
      }
    }
    const json* matrix = Find(node, "matrix");
    const json* t = Find(node, "translation");
    const json* r = Find(node, "rotation");
    const json* s = Find(node, "scale");
    if (matrix) {
      if (t || r || s) Fail(path + " has both a matrix and translation/rotation/scale");
      const std::vector<double> m = Numbers(*matrix, 16, path + ".matrix");
      for (int k = 12; k < 15; ++k) {
        if (std::abs(m[k]) > kMaxNodeTranslation)
          Fail(path + ".matrix[" + std::to_string(k) + "] = " + Num(m[k]) + ": a translation beyond " +
               std::to_string(int(kMaxNodeTranslation)) + " m is not a hand's");
      }
      for (int c = 0; c < 4; ++c) {
        for (int k = 0; k < 4; ++k) local_[i][c][k] = m[c * 4 + k];
      }
    } else {
      glm::dmat4 m(1.0);
      if (t) {
        const auto v = Numbers(*t, 3, path + ".translation");
        for (int k = 0; k < 3; ++k) {
          if (std::abs(v[k]) > kMaxNodeTranslation)
            Fail(path + ".translation[" + std::to_string(k) + "] = " + Num(v[k]) + ": beyond " +
                 std::to_string(int(kMaxNodeTranslation)) + " m, not a hand's (glTF units are metres)");
        }
        m[3] = glm::dvec4(v[0], v[1], v[2], 1.0);
      }
      if (r) {
        const auto q = Numbers(*r, 4, path + ".rotation");
        glm::dquat quat(q[3], q[0], q[1], q[2]);
        const double len = glm::length(quat);
        if (len < 1e-6) Fail(path + ".rotation is a zero quaternion");
        const glm::dmat4 rotation = glm::mat4_cast(quat / len);
        m = m * rotation;
      }
      if (s) {
        const auto v = Numbers(*s, 3, path + ".scale");
        for (int k = 0; k < 3; ++k) {
          if (!(std::abs(v[k]) >= kMinNodeScale && std::abs(v[k]) <= kMaxNodeScale))
            Fail(path + ".scale[" + std::to_string(k) + "] = " + Num(v[k]) + " is outside " + Num(kMinNodeScale) +
                 ".." + Num(kMaxNodeScale) + " (a zero or absurd scale)");
        }
        m = m * glm::scale(glm::dmat4(1.0), glm::dvec3(v[0], v[1], v[2]));
      }
      local_[i] = m;
    }
  }
  // A parent chain longer than the node count is a cycle.
  for (size_t i = 0; i < n; ++i) {
    size_t steps = 0;
    for (int64_t p = parent_[i]; p >= 0; p = parent_[p]) {
      if (++steps > n) Fail("node " + std::to_string(i) + " is its own ancestor (cycle in nodes[].children)");
    }
  }
}

void Reader::AddAttributeInfo(const std::string& name, const Accessor& a, long long draco_bytes,
                              const std::string& group) {
  GlbAttributeInfo attribute;
  attribute.name = name;
  attribute.type = a.type;
  attribute.component_type = a.component_type;
  attribute.count = a.count;
  attribute.raw_bytes = a.count * a.components * ComponentSize(a.component_type);
  attribute.draco_bytes = draco_bytes;
  attribute.draco_group = group;
  // Merged primitives add up per attribute.
  for (GlbAttributeInfo& existing : info_->attributes) {
    if (existing.name == name) {
      existing.count += attribute.count;
      existing.raw_bytes += attribute.raw_bytes;
      if (existing.draco_bytes >= 0 && draco_bytes >= 0) existing.draco_bytes += draco_bytes;
      return;
    }
  }
  info_->attributes.push_back(attribute);
}

constexpr const char* kAttributeNames[] = {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"};

// What glTF (core, no KHR_mesh_quantization) allows for each skinned-mesh attribute.
void CheckAttributeFormat(const std::string& name, const Accessor& a, const std::string& user) {
  const int want = name == "POSITION" || name == "NORMAL" ? 3 : 4;
  if (a.components != want) {
    throw ModelError(user + ": accessor type " + a.type + ", expected " + (want == 3 ? "VEC3" : "VEC4"));
  }
  if ((name == "POSITION" || name == "NORMAL") && a.component_type != kFloat) {
    throw ModelError(user + ": only FLOAT is supported (KHR_mesh_quantization is not)");
  }
  if (name == "JOINTS_0" && a.component_type != kUnsignedByte && a.component_type != kUnsignedShort) {
    throw ModelError(user + ": JOINTS_0 must be UNSIGNED_BYTE or UNSIGNED_SHORT");
  }
  if (name == "WEIGHTS_0" && !(a.component_type == kFloat || (a.normalized && (a.component_type == kUnsignedByte ||
                                                                               a.component_type == kUnsignedShort)))) {
    throw ModelError(user + ": WEIGHTS_0 must be FLOAT or normalised UNSIGNED_BYTE/UNSIGNED_SHORT");
  }
}

std::optional<std::pair<uint64_t, Accessor>> Reader::AttributeAccessor(const json& attributes, const char* name,
                                                                       const std::string& user) const {
  const json* accessor_index = Find(attributes, name);
  if (!accessor_index) return std::nullopt;
  const uint64_t ai = Index(*accessor_index, accessor_count_, user, "accessor");
  const Accessor a = ParseAccessor(ai, user);
  CheckAttributeFormat(name, a, source_ + ": " + user);
  return std::pair{ai, a};
}

void Reader::ReadDracoPrimitive(const json& primitive, const json& extension, const std::string& path,
                                PrimitiveData& out) {
  const std::string ext_path = path + ".extensions.KHR_draco_mesh_compression";
  const json* view_index = Find(extension, "bufferView");
  if (!view_index) Fail(ext_path + ".bufferView is missing");
  const uint64_t view = Index(*view_index, views_.size(), ext_path + ".bufferView", "buffer view");
  ClaimView(view, ext_path);
  const json* ids = Find(extension, "attributes");
  if (!ids || !ids->is_object()) Fail(ext_path + ".attributes is missing or not an object");
  const BufferView& v = views_[view];
  DracoStreamSizes sizes;
  const std::unique_ptr<draco::Mesh> mesh =
      DecodeDracoMesh(chunks_.bin.subspan(v.offset, v.length), source_ + ": " + ext_path, &sizes);
  const json& attributes = *Find(primitive, "attributes");  // checked by ReadPrimitive
  const uint64_t points = mesh->num_points();
  info_->draco = true;
  info_->draco_bytes += v.length;
  info_->draco_connectivity_bytes += sizes.connectivity_bytes;
  info_->draco_method = sizes.encoder_method == 0 ? "sequential" : "edgebreaker";
  info_->draco_version = std::to_string(sizes.version_major) + "." + std::to_string(sizes.version_minor);

  // Which glTF attribute each Draco unique id carries, for the size report.
  std::map<uint32_t, std::string> id_names;
  for (const char* name : kAttributeNames) {
    if (const json* id = Find(*ids, name); id && id->is_number_unsigned()) id_names[id->get<uint32_t>()] = name;
  }
  for (const char* name : kAttributeNames) {
    const std::string user = path + ".attributes." + name;
    const auto found = AttributeAccessor(attributes, name, user);
    if (!found) continue;
    const auto& [ai, a] = *found;
    const json* id = Find(*ids, name);
    if (!id) Fail(ext_path + ".attributes has no " + name + " although the primitive uses it");
    const uint64_t uid = Unsigned(*id, ext_path + ".attributes." + name);
    const draco::PointAttribute* att =
        uid <= std::numeric_limits<uint32_t>::max() ? mesh->GetAttributeByUniqueId(uint32_t(uid)) : nullptr;
    if (!att)
      Fail(ext_path + ".attributes." + name + " = " + std::to_string(uid) + " is not an attribute of the Draco stream");
    if (a.count != points) {
      Fail("accessor " + std::to_string(ai) + " (" + name + ") says " + std::to_string(a.count) +
           " elements but the Draco stream decodes " + std::to_string(points) + " points");
    }
    if (att->num_components() != a.components) {
      Fail(std::string(name) + ": accessor type " + a.type + " but the Draco attribute has " +
           std::to_string(att->num_components()) + " components");
    }
    const bool is_float = att->data_type() == draco::DT_FLOAT32 || att->data_type() == draco::DT_FLOAT64;
    if (is_float != (a.component_type == kFloat)) {
      Fail(std::string(name) + ": accessor component type " + std::to_string(a.component_type) +
           " disagrees with the Draco attribute's data type");
    }
    if (att->size() == 0) Fail(std::string(name) + ": the Draco attribute has no values");
    // Size report: the bytes of the Draco attribute group holding this attribute.
    long long group_bytes = -1;
    std::string group_names;
    for (const auto& group : sizes.attribute_groups) {
      if (std::find(group.unique_ids.begin(), group.unique_ids.end(), uint32_t(uid)) == group.unique_ids.end())
        continue;
      group_bytes = static_cast<long long>(group.bytes);
      if (group.unique_ids.size() > 1) {
        for (uint32_t member : group.unique_ids) {
          if (!group_names.empty()) group_names += "+";
          group_names += id_names.count(member) ? id_names[member] : "#" + std::to_string(member);
        }
      }
    }
    AddAttributeInfo(name, a, group_bytes, group_names);

    const int comps = a.components;
    const std::string n(name);
    std::vector<float>* floats = n == "POSITION"    ? &out.positions
                                 : n == "NORMAL"    ? &out.normals
                                 : n == "WEIGHTS_0" ? &out.weights
                                                    : nullptr;
    // Integers are read as such and normalised here (Draco's own normalised conversion depends
    // on a flag the stream may not carry).
    const double scale =
        !is_float && a.normalized ? 1.0 / double((uint64_t{1} << (8 * ComponentSize(a.component_type))) - 1) : 1.0;
    if (floats)
      floats->resize(points * comps);
    else
      out.joints.resize(points * comps);
    for (uint64_t p = 0; p < points; ++p) {
      const draco::AttributeValueIndex value = att->mapped_index(draco::PointIndex(uint32_t(p)));
      if (value.value() >= att->size()) Fail(n + ": Draco point " + std::to_string(p) + " maps outside the attribute");
      bool ok;
      if (is_float) {
        ok = att->ConvertValue<float>(value, int8_t(comps), floats->data() + p * comps);
      } else {
        uint32_t tmp[4];
        ok = att->ConvertValue<uint32_t>(value, int8_t(comps), tmp);
        for (int c = 0; c < comps; ++c) {
          if (floats)
            (*floats)[p * comps + c] = float(tmp[c] * scale);
          else
            out.joints[p * comps + c] = tmp[c];
        }
      }
      if (!ok) Fail(n + ": Draco could not convert the value of point " + std::to_string(p));
    }
  }
  const uint64_t faces = mesh->num_faces();
  if (const json* indices = Find(primitive, "indices")) {
    const uint64_t ai = Index(*indices, accessor_count_, path + ".indices", "accessor");
    const Accessor a = ParseAccessor(ai, path + ".indices");
    if (a.count != faces * 3) {
      Fail("accessor " + std::to_string(ai) + " (indices) says " + std::to_string(a.count) +
           " indices but the Draco stream decodes " + std::to_string(faces) + " triangles");
    }
    AddAttributeInfo("indices", a, static_cast<long long>(sizes.connectivity_bytes), "");
  }
  out.indices.resize(faces * 3);
  for (uint64_t f = 0; f < faces; ++f) {
    const auto& face = mesh->face(draco::FaceIndex(uint32_t(f)));
    for (int k = 0; k < 3; ++k) {
      const uint32_t idx = face[k].value();
      if (idx >= points)
        Fail("Draco triangle " + std::to_string(f) + " uses point " + std::to_string(idx) + " of " +
             std::to_string(points));
      out.indices[f * 3 + k] = idx;
    }
  }
}

void Reader::ReadPlainPrimitive(const json& primitive, const std::string& path, PrimitiveData& out) {
  const json& attributes = *Find(primitive, "attributes");  // checked by ReadPrimitive
  uint64_t count = 0;
  for (const char* name : kAttributeNames) {
    const std::string user = path + ".attributes." + name;
    const auto found = AttributeAccessor(attributes, name, user);
    if (!found) continue;
    const auto& [ai, a] = *found;
    const std::string n(name);
    if (count != 0 && a.count != count) {
      Fail(user + ": " + std::to_string(a.count) + " elements but the primitive's other attributes have " +
           std::to_string(count));
    }
    count = a.count;
    const std::vector<double> values = ReadAccessor(a, ai, user);
    AddAttributeInfo(name, a, -1, "");
    if (n == "POSITION")
      out.positions.assign(values.begin(), values.end());
    else if (n == "NORMAL")
      out.normals.assign(values.begin(), values.end());
    else if (n == "WEIGHTS_0")
      out.weights.assign(values.begin(), values.end());
    else
      out.joints.assign(values.begin(), values.end());
  }
  if (const json* indices = Find(primitive, "indices")) {
    const uint64_t ai = Index(*indices, accessor_count_, path + ".indices", "accessor");
    const Accessor a = ParseAccessor(ai, path + ".indices");
    if (a.components != 1 ||
        (a.component_type != kUnsignedByte && a.component_type != kUnsignedShort && a.component_type != kUnsignedInt)) {
      Fail(path + ".indices: must be an unsigned SCALAR accessor");
    }
    const std::vector<double> values = ReadAccessor(a, ai, path + ".indices");
    AddAttributeInfo("indices", a, -1, "");
    out.indices.resize(values.size());
    for (size_t i = 0; i < values.size(); ++i) {
      if (values[i] >= double(count)) {
        Fail(path + ".indices[" + std::to_string(i) + "] = " + std::to_string(uint64_t(values[i])) +
             " but the primitive has " + std::to_string(count) + " vertices");
      }
      out.indices[i] = uint32_t(values[i]);
    }
  } else {
    out.indices.resize(count);
    for (uint64_t i = 0; i < count; ++i) out.indices[i] = uint32_t(i);
  }
  if (out.indices.size() % 3 != 0)
    Fail(path + ": " + std::to_string(out.indices.size()) + " indices is not a whole number of triangles");
}

PrimitiveData Reader::ReadPrimitive(const json& primitive, const std::string& path) {
  if (!primitive.is_object()) Fail(path + " is not an object");
  if (const json* mode = Find(primitive, "mode")) {
    if (!mode->is_number_integer() || mode->get<int64_t>() != 4)
      Fail(path + ".mode is not 4 (TRIANGLES): only triangle meshes are supported");
  }
  const json* attributes = Find(primitive, "attributes");
  if (!attributes || !attributes->is_object()) Fail(path + ".attributes is missing or not an object");
  for (const char* needed : {"POSITION", "JOINTS_0", "WEIGHTS_0"}) {
    if (!Find(*attributes, needed))
      Fail(path + ".attributes has no " + needed + " (a skinned mesh needs POSITION, JOINTS_0, WEIGHTS_0)");
  }
  if (Find(*attributes, "JOINTS_1") || Find(*attributes, "WEIGHTS_1"))
    Fail(path + ": more than 4 influences per vertex (JOINTS_1/WEIGHTS_1) are not supported");
  if (Find(primitive, "targets")) Fail(path + ": morph targets are not supported");
  PrimitiveData data;
  const json* extensions = Find(primitive, "extensions");
  const json* draco = extensions ? Find(*extensions, "KHR_draco_mesh_compression") : nullptr;
  if (draco) {
    ReadDracoPrimitive(primitive, *draco, path, data);
  } else {
    ReadPlainPrimitive(primitive, path, data);
  }
  if (data.positions.empty() || data.joints.empty() || data.weights.empty())
    Fail(path + ": POSITION, JOINTS_0 or WEIGHTS_0 decoded empty");
  if (data.indices.empty()) Fail(path + ": no triangles");
  return data;
}

HandModel Reader::Read() {
  info_->file_bytes = bytes_.size();
  chunks_ = ParseGlbContainer(bytes_, source_);
  info_->json_bytes = chunks_.json.size();
  info_->bin_bytes = chunks_.bin.size();
  if (JsonDepth(chunks_.json) > kMaxJsonDepth)
    Fail("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  gltf_ = json::parse(chunks_.json.begin(), chunks_.json.end(), nullptr, /*allow_exceptions=*/false);
  if (gltf_.is_discarded()) Fail("the JSON chunk is not valid JSON");
  if (!gltf_.is_object()) Fail("the JSON chunk is not a JSON object");
  const json* asset = Find(gltf_, "asset");
  const json* version = asset ? Find(*asset, "version") : nullptr;
  if (!version || !version->is_string() || version->get<std::string>().rfind("2.", 0) != 0)
    Fail("asset.version is missing or not 2.x");
  if (const json* generator = Find(*asset, "generator"); generator && generator->is_string())
    info_->generator = generator->get<std::string>();
  if (const json* required = Find(gltf_, "extensionsRequired")) {
    if (!required->is_array()) Fail("extensionsRequired is not an array");
    for (const json& e : *required) {
      if (!e.is_string() || e.get<std::string>() != "KHR_draco_mesh_compression") {
        Fail("requires extension " + (e.is_string() ? e.get<std::string>() : e.dump()) +
             ", which handrig does not support");
      }
    }
  }
  ParseBuffersAndViews();
  ParseNodes();
  const size_t node_count = node_names_.size();

  // The skinned mesh: the first node with both a mesh and a skin.
  const json& nodes = *Find(gltf_, "nodes");  // checked by ParseNodes
  const json* meshes = Find(gltf_, "meshes");
  const size_t mesh_count = meshes && meshes->is_array() ? meshes->size() : 0;
  const json* skins = Find(gltf_, "skins");
  const size_t skin_count = skins && skins->is_array() ? skins->size() : 0;
  int64_t mesh_node = -1;
  for (size_t i = 0; i < node_count && mesh_node < 0; ++i) {
    const std::string path = "nodes[" + std::to_string(i) + "]";
    const auto mesh = OptionalIndex(nodes[i], "mesh", mesh_count, path, "mesh");
    const auto skin = OptionalIndex(nodes[i], "skin", skin_count, path, "skin");
    if (mesh && skin) mesh_node = int64_t(i);
  }
  if (mesh_node < 0) Fail("no skinned mesh: no node has both a mesh and a skin");
  const std::string node_path = "nodes[" + std::to_string(mesh_node) + "]";
  const uint64_t mesh_index = *OptionalIndex(nodes[mesh_node], "mesh", mesh_count, node_path, "mesh");
  const uint64_t skin_index = *OptionalIndex(nodes[mesh_node], "skin", skin_count, node_path, "skin");

  // The skin: 25 joints named as WebXR's, each once.
  const std::string skin_path = "skins[" + std::to_string(skin_index) + "]";
  const json& skin = (*skins)[skin_index];
  if (!skin.is_object()) Fail(skin_path + " is not an object");
  const json& skin_joints = Array(skin, "joints", skin_path);
  if (skin_joints.empty()) Fail(skin_path + ".joints is empty");
  std::vector<int> skin_to_webxr(skin_joints.size(), -1);
  std::vector<int64_t> webxr_node(kJointCount, -1);
  for (size_t s = 0; s < skin_joints.size(); ++s) {
    const std::string jpath = skin_path + ".joints[" + std::to_string(s) + "]";
    const uint64_t node = Index(skin_joints[s], node_count, jpath, "node");
    const std::string& name = node_names_[node];
    const std::optional<int> joint = JointByName(name);
    if (!joint) {
      Fail(jpath + " is node " + std::to_string(node) + " named '" + name +
           "', not a WebXR joint name (e.g. 'wrist', 'index-finger-tip')");
    }
    if (webxr_node[*joint] >= 0) Fail(jpath + ": joint '" + name + "' appears twice in the skin");
    webxr_node[*joint] = int64_t(node);
    skin_to_webxr[s] = *joint;
  }
  std::string missing;
  for (int j = 0; j < kJointCount; ++j) {
    if (webxr_node[j] < 0) missing += (missing.empty() ? "" : ", ") + std::string(kJointNames[j]);
  }
  if (!missing.empty()) Fail(skin_path + " lacks the WebXR joints: " + missing);

  // Inverse bind matrices (identity when absent), in skin order.
  std::vector<std::array<float, 16>> ibm(skin_joints.size());
  for (auto& m : ibm) m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (const json* ibm_index = Find(skin, "inverseBindMatrices")) {
    const uint64_t ai = Index(*ibm_index, accessor_count_, skin_path + ".inverseBindMatrices", "accessor");
    const Accessor a = ParseAccessor(ai, skin_path + ".inverseBindMatrices");
    if (a.type != "MAT4" || a.component_type != kFloat)
      Fail(skin_path + ".inverseBindMatrices must be a FLOAT MAT4 accessor");
    if (a.count < skin_joints.size()) {
      Fail(skin_path + ".inverseBindMatrices has " + std::to_string(a.count) + " matrices for " +
           std::to_string(skin_joints.size()) + " joints");
    }
    const std::vector<double> values = ReadAccessor(a, ai, skin_path + ".inverseBindMatrices");
    for (size_t s = 0; s < skin_joints.size(); ++s) {
      for (int k = 0; k < 16; ++k) {
        const double v = values[s * 16 + k];
        if (!std::isfinite(v)) Fail(skin_path + ".inverseBindMatrices: matrix " + std::to_string(s) + " is not finite");
        ibm[s][k] = float(v);
      }
      // glTF: inverse bind matrices are affine (last row 0 0 0 1), as the writer insists too.
      if (std::abs(ibm[s][3]) > 1e-6f || std::abs(ibm[s][7]) > 1e-6f || std::abs(ibm[s][11]) > 1e-6f ||
          std::abs(ibm[s][15] - 1.0f) > 1e-6f) {
        Fail(skin_path + ".inverseBindMatrices: matrix " + std::to_string(s) +
             " is not affine (last row must be 0 0 0 1)");
      }
    }
  }

  // The mesh: every primitive merged into one.
  const std::string mesh_path = "meshes[" + std::to_string(mesh_index) + "]";
  const json& mesh = (*meshes)[mesh_index];
  const json& primitives = Array(mesh, "primitives", mesh_path);
  if (primitives.empty()) Fail(mesh_path + ".primitives is empty");
  if (primitives.size() > kMaxPrimitives) {
    Fail(mesh_path + ".primitives lists " + std::to_string(primitives.size()) + " primitives, more than " +
         std::to_string(kMaxPrimitives));
  }
  HandModel model;
  ModelMesh& out = model.mesh;
  std::map<std::string, PrimitiveData> decoded;  // by the primitive's JSON (sizes in info_ counted once)
  size_t distinct_vertices = 0;
  for (size_t p = 0; p < primitives.size(); ++p) {
    const std::string path = mesh_path + ".primitives[" + std::to_string(p) + "]";
    // A primitive listed again is decoded once; merging its copies is bounded below.
    const std::string key = primitives[p].dump(-1, ' ', false, json::error_handler_t::replace);
    auto cached = decoded.find(key);
    if (cached == decoded.end()) {
      in_primitive_ = true;
      PrimitiveData fresh = ReadPrimitive(primitives[p], path);
      in_primitive_ = false;
      distinct_vertices += fresh.positions.size() / 3;
      cached = decoded.emplace(key, std::move(fresh)).first;
    }
    PrimitiveData data = cached->second;
    if (out.vertex_count() + data.positions.size() / 3 > kMaxRepeats * distinct_vertices) {
      Fail(path + ": the primitives repeat the same data more than " + std::to_string(kMaxRepeats) +
           " times (the merged mesh would outgrow the file)");
    }
    const size_t base = out.vertex_count();
    const size_t count = data.positions.size() / 3;
    if (base + count > kMaxElements) Fail(mesh_path + ": too many vertices");
    for (size_t i = 0; i < data.positions.size(); ++i) {
      if (!std::isfinite(data.positions[i]))
        Fail(path + ": vertex " + std::to_string(i / 3) + " position is not finite (NaN or infinity)");
    }
    if (data.normals.empty()) {
      data.normals.resize(data.positions.size());
      ComputeVertexNormals(data.positions, count, data.indices, data.normals);
    }
    for (size_t v = 0; v < count; ++v) {
      const float* nrm = &data.normals[v * 3];
      const double len = std::sqrt(double(nrm[0]) * nrm[0] + double(nrm[1]) * nrm[1] + double(nrm[2]) * nrm[2]);
      if (!std::isfinite(len) || len < 1e-6)
        Fail(path + ": vertex " + std::to_string(v) + " normal is zero or not finite");
      const float* w = &data.weights[v * 4];
      double sum = 0.0;
      for (int k = 0; k < 4; ++k) {
        if (!std::isfinite(w[k]) || w[k] < 0.0f)
          Fail(path + ": vertex " + std::to_string(v) + " weight " + std::to_string(k) + " is negative or not finite");
        sum += w[k];
        const uint32_t j = data.joints[v * 4 + k];
        if (j >= skin_joints.size()) {
          Fail(path + ": vertex " + std::to_string(v) + " uses joint " + std::to_string(j) + " but the skin has " +
               std::to_string(skin_joints.size()));
        }
        out.joints.push_back(uint16_t(skin_to_webxr[j]));
      }
      if (std::abs(sum - 1.0) > kReadWeightSumTolerance) {
        Fail(path + ": vertex " + std::to_string(v) + " weights sum to " + std::to_string(sum) +
             ", not 1 (weights are not normalised)");
      }
    }
    out.positions.insert(out.positions.end(), data.positions.begin(), data.positions.end());
    out.normals.insert(out.normals.end(), data.normals.begin(), data.normals.end());
    out.weights.insert(out.weights.end(), data.weights.begin(), data.weights.end());
    for (uint32_t i : data.indices) out.indices.push_back(uint32_t(base + i));
  }
  info_->primitive_count = int(primitives.size());
  // Same limit as the writer: a bigger "hand" is not in metres.
  double lo[3] = {out.positions[0], out.positions[1], out.positions[2]}, hi[3] = {lo[0], lo[1], lo[2]};
  for (size_t i = 0; i < out.positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], double(out.positions[i]));
    hi[i % 3] = std::max(hi[i % 3], double(out.positions[i]));
  }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (extent > kMaxModelExtent) {
    Fail(mesh_path + ": the mesh is " + std::to_string(extent) + " m across, more than " +
         std::to_string(kMaxModelExtent) + " m: a hand model's positions are in metres");
  }
  // Indices last in the report.
  std::stable_partition(info_->attributes.begin(), info_->attributes.end(),
                        [](const GlbAttributeInfo& a) { return a.name != "indices"; });

  // Joints: hand space = the scene's frame; parents = nearest joint ancestors.
  std::vector<int> node_joint(node_count, -1);
  for (int j = 0; j < kJointCount; ++j) node_joint[webxr_node[j]] = j;
  std::vector<glm::dmat4> world(node_count);
  std::vector<uint8_t> done(node_count, 0);
  for (size_t i = 0; i < node_count; ++i) {
    std::vector<int64_t> chain;
    for (int64_t p = int64_t(i); p >= 0 && !done[p]; p = parent_[p]) chain.push_back(p);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      world[*it] = parent_[*it] >= 0 ? world[parent_[*it]] * local_[*it] : local_[*it];
      done[*it] = 1;
    }
  }
  model.joints.resize(kJointCount);
  bool any_joint_parent = false;
  for (int j = 0; j < kJointCount; ++j) {
    ModelJoint& joint = model.joints[j];
    joint.name = std::string(kJointNames[j]);
    int64_t ancestor = parent_[webxr_node[j]];
    while (ancestor >= 0 && node_joint[ancestor] < 0) ancestor = parent_[ancestor];
    joint.parent = ancestor >= 0 ? node_joint[ancestor] : -1;
    any_joint_parent |= joint.parent >= 0;
    const glm::dmat4 local =
        joint.parent >= 0 ? glm::inverse(world[ancestor]) * world[webxr_node[j]] : world[webxr_node[j]];
    const std::string what = "joint '" + joint.name + "' (node " + std::to_string(webxr_node[j]) + ")";
    try {
      DecomposeRigid(local, joint.translation, joint.rotation, what.c_str());
    } catch (const ModelError& e) {
      Fail(e.what());
    }
    const double distance = glm::length(glm::dvec3(joint.translation[0], joint.translation[1], joint.translation[2]));
    if (!(distance <= kMaxNodeTranslation)) {
      Fail(what + " is " + Num(distance) + " m from its parent, beyond " +
           std::to_string(int(kMaxNodeTranslation)) + " m: not a hand's");
    }
  }
  for (size_t s = 0; s < skin_joints.size(); ++s) model.joints[skin_to_webxr[s]].inverse_bind = ibm[s];
  model.layout = any_joint_parent ? SkeletonLayout::Nested : SkeletonLayout::WebXR;

  // Name and extras: the scene's, else the asset's / mesh's.
  const json* scene = nullptr;
  if (const json* scenes = Find(gltf_, "scenes"); scenes && scenes->is_array() && !scenes->empty()) {
    uint64_t s = 0;
    if (const json* chosen = Find(gltf_, "scene")) s = Index(*chosen, scenes->size(), "scene", "scene");
    scene = &(*scenes)[s];
  }
  auto name_of = [](const json* object) -> std::string {
    const json* name = object ? Find(*object, "name") : nullptr;
    return name && name->is_string() ? name->get<std::string>() : std::string();
  };
  model.name = name_of(scene);
  if (model.name.empty() && scene) {
    // The scene's first root node (handrig names it after the model).
    if (const json* roots = Find(*scene, "nodes"); roots && roots->is_array() && !roots->empty()) {
      model.name = node_names_[Index((*roots)[0], node_count, "scene.nodes[0]", "node")];
    }
  }
  if (model.name.empty()) model.name = name_of(&mesh);
  if (model.name.empty()) model.name = "hand";
  const json* extras = scene ? Find(*scene, "extras") : nullptr;
  if (!extras) extras = Find(*asset, "extras");
  if (extras) model.extras_json = extras->is_object() ? extras->dump() : json{{"extras", *extras}}.dump();
  return model;
}

}  // namespace

HandModel DecodeHandModelGlb(std::span<const uint8_t> bytes, const std::string& source, GlbFileInfo* info) {
  if (info) *info = GlbFileInfo{};
  Reader reader(bytes, source, info);
  return reader.Read();
}

HandModel ReadHandModelGlb(const std::string& path, GlbFileInfo* info) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) throw ModelError(path + ": cannot open: " + std::strerror(errno));
  const std::streamoff size = file.tellg();
  if (size < 0) throw ModelError(path + ": cannot read its size");
  if (uint64_t(size) > 0xFFFFFFFFu)
    throw ModelError(path + ": " + std::to_string(size) + " bytes is more than a glb can hold (4 GiB)");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  file.seekg(0);
  if (!file.read(reinterpret_cast<char*>(bytes.data()), size)) throw ModelError(path + ": read failed");
  return DecodeHandModelGlb(bytes, path, info);
}

}  // namespace handrig::io
