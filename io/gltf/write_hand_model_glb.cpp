// WriteHandModelGlb: HandModel -> draco::Scene -> draco::GltfEncoder -> JSON chunk rewrite -> file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <numeric>
#include <span>
#include <string>

#include <draco/attributes/point_attribute.h>
#include <draco/compression/draco_compression_options.h>
#include <draco/compression/expert_encode.h>
#include <draco/core/draco_version.h>
#include <draco/core/encoder_buffer.h>
#include <draco/io/gltf_encoder.h>
#include <draco/scene/scene.h>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "core/hand_joints.h"
#include "core/parallel_for.h"
#include "io/gltf/atomic_file.h"
#include "io/gltf/glb_container.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/skin_slots.h"
#include "io/gltf/skin_weights.h"
#include "io/gltf/vertex_normals.h"
#include "io/text/utf8.h"

namespace handrig::io {
namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& what) { throw ModelError("WriteHandModelGlb: " + what); }

// Draco's glTF encoder writes names into its JSON as they are, unescaped: the scene it encodes
// carries these placeholders and the real name is set through the JSON library afterwards.
constexpr const char* kNamePlaceholder = "handrig.model-name";
constexpr const char* kMeshNamePlaceholder = "handrig.model-name-mesh";

void CheckOptions(const DracoOptions& o) {
  if (!(o.max_position_error > 0.0) || !std::isfinite(o.max_position_error)) {
    Fail("max_position_error must be a positive number of metres, got " + std::to_string(o.max_position_error));
  }
  if (o.normal_bits < 1 || o.normal_bits > 30) Fail("normal_bits must be 1..30, got " + std::to_string(o.normal_bits));
  // Each of 4 weights may be off by half a step of 1/(2^bits - 1): 11 bits keep the sum within 1e-3.
  if (o.weight_bits < 11 || o.weight_bits > 30) {
    Fail("weight_bits must be 11..30 (fewer bits cannot keep decoded weight sums within 1e-3), got " +
         std::to_string(o.weight_bits));
  }
  if (o.compression_level < 0 || o.compression_level > 10) {
    Fail("compression_level must be 0..10, got " + std::to_string(o.compression_level));
  }
}

// Smallest position bits whose worst-case error (half a quantisation step on each axis, so
// sqrt(3)/2 steps in distance) stays within max_error for a mesh `extent` metres across.
int PositionBits(double extent, double max_error, double* bound) {
  for (int bits = 1; bits <= 30; ++bits) {
    const double step = extent / double((uint64_t{1} << bits) - 1);
    const double error = std::sqrt(3.0) * 0.5 * step;
    if (error <= max_error) {
      *bound = error;
      return bits;
    }
  }
  Fail("max_position_error " + std::to_string(max_error) + " m is too small for a mesh " + std::to_string(extent) +
       " m across (needs more than 30 quantisation bits)");
}

void CheckModel(const HandModel& model, const json& extras) {
  const ModelMesh& m = model.mesh;
  if (m.positions.empty() || m.positions.size() % 3 != 0) {
    Fail("mesh.positions must hold 3 floats per vertex and at least one vertex, got " +
         std::to_string(m.positions.size()) + " floats");
  }
  const size_t n = m.vertex_count();
  if (n > size_t(std::numeric_limits<int32_t>::max())) Fail("too many vertices for Draco: " + std::to_string(n));
  if (m.indices.empty() || m.indices.size() % 3 != 0) {
    Fail("mesh.indices must hold 3 indices per triangle and at least one triangle, got " +
         std::to_string(m.indices.size()));
  }
  if (!m.normals.empty() && m.normals.size() != m.positions.size()) {
    Fail("mesh.normals has " + std::to_string(m.normals.size()) + " floats, expected " +
         std::to_string(m.positions.size()) + " (or none, to compute them)");
  }
  if (m.joints.size() != n * 4)
    Fail("mesh.joints has " + std::to_string(m.joints.size()) + " entries, expected 4 per vertex (" +
         std::to_string(n * 4) + ")");
  if (m.weights.size() != n * 4)
    Fail("mesh.weights has " + std::to_string(m.weights.size()) + " entries, expected 4 per vertex (" +
         std::to_string(n * 4) + ")");
  for (size_t i = 0; i < m.positions.size(); ++i) {
    if (!std::isfinite(m.positions[i])) Fail("vertex " + std::to_string(i / 3) + " has a non-finite position");
  }
  for (size_t i = 0; i < m.indices.size(); ++i) {
    if (m.indices[i] >= n) {
      Fail("triangle " + std::to_string(i / 3) + " uses vertex " + std::to_string(m.indices[i]) + " but the mesh has " +
           std::to_string(n) + " vertices");
    }
  }
  if (model.joints.size() != size_t(kJointCount)) {
    Fail("expected the " + std::to_string(kJointCount) + " WebXR joints, got " + std::to_string(model.joints.size()));
  }
  for (int i = 0; i < kJointCount; ++i) {
    const ModelJoint& j = model.joints[i];
    if (j.name != kJointNames[i]) {
      Fail("joint " + std::to_string(i) + " is named '" + j.name + "', expected '" + std::string(kJointNames[i]) +
           "' (joints are in WebXR order)");
    }
    const double qlen = std::sqrt(double(j.rotation[0]) * j.rotation[0] + double(j.rotation[1]) * j.rotation[1] +
                                  double(j.rotation[2]) * j.rotation[2] + double(j.rotation[3]) * j.rotation[3]);
    if (!std::isfinite(qlen) || std::abs(qlen - 1.0) > 1e-3)
      Fail("joint '" + j.name + "' rotation is not a unit quaternion");
    for (float t : j.translation) {
      if (!std::isfinite(t)) Fail("joint '" + j.name + "' translation is not finite");
    }
    for (float v : j.inverse_bind) {
      if (!std::isfinite(v)) Fail("joint '" + j.name + "' inverse_bind is not finite");
    }
    const auto& ib = j.inverse_bind;
    if (std::abs(ib[3]) > 1e-6 || std::abs(ib[7]) > 1e-6 || std::abs(ib[11]) > 1e-6 || std::abs(ib[15] - 1.0f) > 1e-6) {
      Fail("joint '" + j.name +
           "' inverse_bind is not affine (last row must be 0 0 0 1; "
           "SetInverseBindFromPose in io/gltf/skeleton.h computes it from the bind pose)");
    }
  }
  if (model.name.empty() || model.name.size() > 256) Fail("model name must be 1..256 characters");
  if (JointByName(model.name) || JointByName(model.name + "-mesh")) {
    Fail("model name '" + TerminalSafe(model.name) + "' collides with a joint name");
  }
  if (!extras.is_object()) Fail("extras_json must be a JSON object");
  // JSON strings are UTF-8: a name from a file system that is not fails here, with its bytes shown
  // (callers pass io::ValidUtf8 of a file name; the model's JSON never holds invalid text).
  if (!IsValidUtf8(model.name)) Fail("model name '" + TerminalSafe(model.name) + "' is not valid UTF-8");
}

template <typename T>
int AddAttribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, int components, draco::DataType data_type,
                 const T* values) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, components, data_type, false, draco::DataTypeLength(data_type) * components, 0);
  auto att = std::make_unique<draco::PointAttribute>(ga);
  att->SetIdentityMapping();
  att->Reset(mesh.num_points());
  att->buffer()->Write(0, values, sizeof(T) * components * mesh.num_points());
  return mesh.AddAttribute(std::move(att));
}

draco::TrsMatrix ToTrs(const glm::dmat4& local, const std::string& name) {
  std::array<float, 3> t;
  std::array<float, 4> r;
  DecomposeRigid(local, t, r, name.c_str());
  draco::TrsMatrix trs;
  if (t[0] != 0.0f || t[1] != 0.0f || t[2] != 0.0f) trs.SetTranslation(Eigen::Vector3d(t[0], t[1], t[2]));
  if (r[0] != 0.0f || r[1] != 0.0f || r[2] != 0.0f) trs.SetRotation(Eigen::Quaterniond(r[3], r[0], r[1], r[2]));
  return trs;
}

void Link(draco::Scene& scene, draco::SceneNodeIndex parent, draco::SceneNodeIndex child) {
  scene.GetNode(parent)->AddChildIndex(child);
  scene.GetNode(child)->AddParentIndex(parent);
}

// A float attribute of a part whose last two values no point uses: the range the whole mesh's
// values span, so that Draco, which quantises over the values' bounding box, quantises every part
// on one grid (the same value decodes the same in every part).
void AddPartAttribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, int components,
                      const std::vector<float>& values_and_range) {
  const size_t values = values_and_range.size() / components, points = mesh.num_points();
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, components, draco::DT_FLOAT32, false, sizeof(float) * components, 0);
  auto att = std::make_unique<draco::PointAttribute>(ga);
  att->Reset(values);
  att->buffer()->Write(0, values_and_range.data(), values_and_range.size() * sizeof(float));
  att->SetExplicitMapping(points);
  for (uint32_t i = 0; i < points; ++i) att->SetPointMapEntry(draco::PointIndex(i), draco::AttributeValueIndex(i));
  mesh.AddAttribute(std::move(att));
}

// Which part each triangle goes to, for a compressed mesh above options.max_part_vertices (empty:
// one part). Parts are slabs along the longest axis with about equal triangle counts (a histogram
// of centroids: linear time), so each part is compact and its seams short.
std::vector<uint8_t> PartOfTriangle(const ModelMesh& in, const DracoOptions& options, const std::array<float, 3>& lo,
                                    const std::array<float, 3>& hi) {
  const size_t n = in.vertex_count(), tris = in.triangle_count();
  if (!options.compress || options.max_part_vertices == 0 || n <= options.max_part_vertices) return {};
  const size_t parts = std::min<size_t>(kMaxParts, (n + options.max_part_vertices - 1) / options.max_part_vertices);
  int axis = 0;
  for (int k = 1; k < 3; ++k) axis = hi[k] - lo[k] > hi[axis] - lo[axis] ? k : axis;
  constexpr size_t kBins = 4096;
  const double scale = double(kBins) / (3.0 * std::max(1e-9, double(hi[axis]) - lo[axis]));
  auto bin_of = [&](size_t t) {
    double c = 0;
    for (int k = 0; k < 3; ++k) c += double(in.positions[3 * size_t{in.indices[3 * t + k]} + axis]) - lo[axis];
    return std::min(kBins - 1, static_cast<size_t>(std::max(0.0, c * scale)));
  };
  std::vector<size_t> count(kBins, 0);
  for (size_t t = 0; t < tris; ++t) ++count[bin_of(t)];
  std::vector<uint8_t> part_of_bin(kBins);
  size_t seen = 0;
  for (size_t b = 0; b < kBins; ++b) {
    part_of_bin[b] = static_cast<uint8_t>(std::min(parts - 1, (seen + count[b] / 2) * parts / std::max<size_t>(1, tris)));
    seen += count[b];
  }
  std::vector<uint8_t> part_of(tris);
  for (size_t t = 0; t < tris; ++t) part_of[t] = part_of_bin[bin_of(t)];
  return part_of;
}

// The Draco mesh of one part (all of `in` when part_of is empty): one point per vertex, every
// attribute per point, vertices in first use by the part's triangles (all of them, in order, for
// one part). Normals unit length, skin weights canonical (unique joints, sorted, unused slots
// joint 0, float sums of 1).
std::unique_ptr<draco::Mesh> MakeDracoPart(const ModelMesh& in, std::span<const float> normals_in,
                                           const std::vector<uint8_t>& part_of, uint8_t part, size_t joint_count,
                                           std::span<const uint8_t> slots, const std::array<float, 3>& lo, const std::array<float, 3>& hi) {
  const size_t n = in.vertex_count(), tris = in.triangle_count();
  std::vector<uint32_t> used;  // part vertex -> mesh vertex
  std::vector<uint32_t> remap;  // mesh vertex -> part vertex (parts only)
  if (part_of.empty()) {
    used.resize(n);
    std::iota(used.begin(), used.end(), 0u);
  } else {
    remap.assign(n, ~0u);
    for (size_t t = 0; t < tris; ++t) {
      if (part_of[t] != part) continue;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = in.indices[3 * t + k];
        if (remap[v] == ~0u) {
          remap[v] = static_cast<uint32_t>(used.size());
          used.push_back(v);
        }
      }
    }
  }
  const size_t m = used.size();
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(static_cast<uint32_t>(m));
  // Draco copies each attribute: each temporary is dropped once added.
  if (part_of.empty()) {
    AddAttribute(*mesh, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, in.positions.data());
  } else {
    // The part's vertices, then the whole mesh's bounding-box corners.
    std::vector<float> positions(3 * (m + 2));
    for (size_t i = 0; i < m; ++i) std::copy_n(&in.positions[3 * size_t{used[i]}], 3, &positions[3 * i]);
    std::copy_n(lo.data(), 3, &positions[3 * m]);
    std::copy_n(hi.data(), 3, &positions[3 * m + 3]);
    AddPartAttribute(*mesh, draco::GeometryAttribute::POSITION, 3, positions);
  }
  {
    std::vector<float> normals(3 * m);
    for (size_t i = 0; i < m; ++i) {
      const float* p = &normals_in[3 * size_t{used[i]}];
      const double len = std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + double(p[2]) * p[2]);
      if (!std::isfinite(len) || len < 1e-6) Fail("vertex " + std::to_string(used[i]) + " has a zero or non-finite normal");
      for (int k = 0; k < 3; ++k) normals[3 * i + k] = static_cast<float>(p[k] / len);
    }
    AddAttribute(*mesh, draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, normals.data());
  }
  {
    std::vector<uint16_t> joints16(4 * m);
    std::vector<float> weights(4 * m);
    for (size_t i = 0; i < m; ++i) {
      std::copy_n(&in.joints[4 * size_t{used[i]}], 4, &joints16[4 * i]);
      std::copy_n(&in.weights[4 * size_t{used[i]}], 4, &weights[4 * i]);
    }
    CanonicalizeSkinWeights(joints16, weights, m, joint_count, slots);
    {
      const std::vector<uint8_t> joints8(joints16.begin(), joints16.end());  // 25 joints fit a byte
      joints16 = {};
      AddAttribute(*mesh, draco::GeometryAttribute::JOINTS, 4, draco::DT_UINT8, joints8.data());
    }
    if (part_of.empty()) {
      AddAttribute(*mesh, draco::GeometryAttribute::WEIGHTS, 4, draco::DT_FLOAT32, weights.data());
    } else {
      weights.insert(weights.end(), {0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f, 1.0f});  // the range of every part
      AddPartAttribute(*mesh, draco::GeometryAttribute::WEIGHTS, 4, weights);
    }
  }
  size_t faces = 0;
  for (size_t t = 0; t < tris; ++t) faces += part_of.empty() || part_of[t] == part;
  mesh->SetNumFaces(faces);
  size_t f = 0;
  for (size_t t = 0; t < tris; ++t) {
    if (!part_of.empty() && part_of[t] != part) continue;
    uint32_t v[3];
    for (int k = 0; k < 3; ++k) v[k] = part_of.empty() ? in.indices[3 * t + k] : remap[in.indices[3 * t + k]];
    mesh->SetFace(draco::FaceIndex(static_cast<uint32_t>(f++)),
                  {draco::PointIndex(v[0]), draco::PointIndex(v[1]), draco::PointIndex(v[2])});
  }
  return mesh;
}

// One part's Draco stream, encoded the way Draco's glTF encoder encodes a primitive
// (GltfAsset::CompressMeshWithDraco: speed 10 - level, per-attribute quantisation, JOINTS and
// WEIGHTS as generic attributes), with what its accessors need.
struct EncodedPart {
  draco::EncoderBuffer stream;        // the KHR_draco_mesh_compression buffer view's bytes
  int64_t points = 0, faces = 0;      // as encoded (accessor counts)
  std::array<int, 4> ids{};           // POSITION, NORMAL, JOINTS_0, WEIGHTS_0: unique ids in the stream
  std::array<float, 3> min{}, max{};  // POSITION bounds of the part's points
};

EncodedPart EncodePart(draco::Mesh& mesh, const DracoOptions& options, int position_bits) {
  EncodedPart out;
  const draco::PointAttribute* position = mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  out.min = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
  out.max = {-out.min[0], -out.min[1], -out.min[2]};
  for (draco::PointIndex i(0); i < mesh.num_points(); ++i) {
    std::array<float, 3> v;
    position->GetMappedValue(i, v.data());
    for (int k = 0; k < 3; ++k) out.min[k] = std::min(out.min[k], v[k]), out.max[k] = std::max(out.max[k], v[k]);
  }
  const draco::GeometryAttribute::Type types[4] = {draco::GeometryAttribute::POSITION, draco::GeometryAttribute::NORMAL,
                                                   draco::GeometryAttribute::JOINTS, draco::GeometryAttribute::WEIGHTS};
  std::array<int, 4> att{};
  for (int a = 0; a < 4; ++a) {
    att[a] = mesh.GetNamedAttributeId(types[a]);
    if (att[a] < 0) Fail("internal: a part lacks an attribute");
    out.ids[a] = static_cast<int>(mesh.attribute(att[a])->unique_id());
  }
  draco::ExpertEncoder encoder(mesh);
  encoder.SetTrackEncodedProperties(true);
  // Every attribute has one value per point (no seams), so all can follow the positions'
  // connectivity: Draco's default below speed 6 builds and encodes a corner table per attribute
  // (about a third of the encode's CPU time at 1M vertices), for the same decoded values.
  if (options.one_connectivity) encoder.options().SetGlobalBool("split_mesh_on_seams", true);
  const int speed = 10 - options.compression_level;
  encoder.SetSpeedOptions(speed, speed);
  encoder.SetAttributeQuantization(att[0], position_bits);
  encoder.SetAttributeQuantization(att[1], options.normal_bits);
  encoder.SetAttributeQuantization(att[3], options.weight_bits);  // JOINTS_0 are integers: never quantised
  mesh.attribute(att[2])->set_attribute_type(draco::GeometryAttribute::GENERIC);
  mesh.attribute(att[3])->set_attribute_type(draco::GeometryAttribute::GENERIC);
  const draco::Status status = encoder.EncodeToBuffer(&out.stream);
  if (!status.ok()) Fail("Draco encoder failed on a part: " + status.error_msg_string());
  out.points = static_cast<int64_t>(encoder.num_encoded_points());
  out.faces = static_cast<int64_t>(encoder.num_encoded_faces());
  return out;
}

// A stand-in for a part in the scene Draco's glTF encoder writes: one triangle with the part's
// attributes, so the JSON has the part's primitive, accessors and Draco buffer view, which are
// then pointed at the real stream.
std::unique_ptr<draco::Mesh> StandIn() {
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(3);
  const float positions[9] = {0, 0, 0, 0.01f, 0, 0, 0, 0.01f, 0};
  const float normals[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  const uint8_t joints[12] = {};
  const float weights[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  AddAttribute(*mesh, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, positions);
  AddAttribute(*mesh, draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, normals);
  AddAttribute(*mesh, draco::GeometryAttribute::JOINTS, 4, draco::DT_UINT8, joints);
  AddAttribute(*mesh, draco::GeometryAttribute::WEIGHTS, 4, draco::DT_FLOAT32, weights);
  mesh->SetNumFaces(1);
  mesh->SetFace(draco::FaceIndex(0), {draco::PointIndex(0), draco::PointIndex(1), draco::PointIndex(2)});
  return mesh;
}

// The stand-ins' primitives pointed at the parts' streams: the Draco attribute ids, the accessor
// counts and bounds, the index type; the BIN chunk rebuilt with each stand-in's stream replaced
// (every buffer view 4-byte aligned, as Draco writes them). Returns the new BIN.
std::vector<uint8_t> PointPrimitivesAtParts(json& gltf, std::span<const uint8_t> bin, const std::vector<EncodedPart>& parts) {
  json& primitives = gltf["meshes"][0]["primitives"];
  if (!primitives.is_array() || primitives.size() != parts.size()) Fail("unexpected JSON from Draco's glTF encoder (primitives)");
  json& accessors = gltf["accessors"];
  json& views = gltf["bufferViews"];
  std::vector<int> part_of_view(views.size(), -1);
  for (size_t p = 0; p < parts.size(); ++p) {
    json& primitive = primitives[p];
    json& ext = primitive["extensions"]["KHR_draco_mesh_compression"];
    const EncodedPart& part = parts[p];
    const char* names[4] = {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"};
    json ids = json::object();
    for (int a = 0; a < 4; ++a) {
      ids[names[a]] = part.ids[a];
      accessors[primitive["attributes"][names[a]].get<size_t>()]["count"] = part.points;
    }
    ext["attributes"] = ids;
    json& position = accessors[primitive["attributes"]["POSITION"].get<size_t>()];
    position["min"] = part.min;
    position["max"] = part.max;
    json& indices = accessors[primitive["indices"].get<size_t>()];
    indices["count"] = 3 * part.faces;
    indices["componentType"] = part.points <= 0xff ? 5121 : part.points <= 0xffff ? 5123 : 5125;
    indices.erase("min");
    indices.erase("max");
    part_of_view.at(ext["bufferView"].get<size_t>()) = static_cast<int>(p);
  }
  std::vector<uint8_t> out;
  for (size_t v = 0; v < views.size(); ++v) {
    json& view = views[v];
    while (out.size() % 4) out.push_back(0);
    const size_t offset = out.size();
    if (part_of_view[v] >= 0) {
      const draco::EncoderBuffer& stream = parts[part_of_view[v]].stream;
      out.insert(out.end(), stream.data(), stream.data() + stream.size());
    } else {
      const size_t from = view.value("byteOffset", size_t{0}), length = view["byteLength"].get<size_t>();
      if (from + length > bin.size()) Fail("unexpected buffer view from Draco's glTF encoder");
      out.insert(out.end(), bin.begin() + static_cast<std::ptrdiff_t>(from), bin.begin() + static_cast<std::ptrdiff_t>(from + length));
    }
    view["byteOffset"] = offset;
    view["byteLength"] = out.size() - offset;
  }
  while (out.size() % 4) out.push_back(0);
  gltf["buffers"][0]["byteLength"] = out.size();
  return out;
}

}  // namespace

std::vector<uint8_t> EncodeHandModelGlb(const HandModel& model, const DracoOptions& options, GlbWriteStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  CheckOptions(options);
  const json extras = json::parse(model.extras_json, nullptr, /*allow_exceptions=*/false);
  if (extras.is_discarded()) Fail("extras_json is not valid JSON");
  CheckModel(model, extras);
  const std::vector<glm::dmat4> world = HandSpaceJointMatrices(model.joints);
  const ModelMesh& in = model.mesh;
  const size_t n = in.vertex_count();

  std::array<float, 3> lo{in.positions[0], in.positions[1], in.positions[2]}, hi = lo;
  for (size_t v = 0; v < n; ++v) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], in.positions[v * 3 + k]);
      hi[k] = std::max(hi[k], in.positions[v * 3 + k]);
    }
  }
  const double extent = std::max({double(hi[0]) - lo[0], double(hi[1]) - lo[1], double(hi[2]) - lo[2]});
  if (extent > kMaxModelExtent) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "the mesh is %.1f m across: positions must be in metres (a hand is about 0.2 m; "
                  "millimetres need a factor 0.001)",
                  extent);
    Fail(text);
  }
  int position_bits = 0;
  double position_bound = 0.0;
  if (options.compress) position_bits = PositionBits(extent, options.max_position_error, &position_bound);

  // Normals computed over the whole mesh (a part's seam vertices need their full fan).
  std::vector<float> computed_normals;
  if (in.normals.empty()) {
    computed_normals.resize(in.positions.size());
    ComputeVertexNormals(in.positions, n, in.indices, computed_normals);
  }
  const std::span<const float> normals_in = in.normals.empty() ? std::span<const float>(computed_normals) : in.normals;
  const std::vector<uint8_t> part_of = PartOfTriangle(in, options, lo, hi);
  // One slot table for the whole mesh: a seam vertex is written alike in every part.
  std::vector<uint8_t> slots;
  if (options.compress) slots = PreferredSkinSlots(in.joints, in.weights, n, model.joints.size());
  const size_t parts = part_of.empty() ? 1 : size_t{*std::max_element(part_of.begin(), part_of.end())} + 1;

  // Compressed: the parts (one or several) are encoded here, on encode_threads threads (each
  // builds its part, encodes it and frees it), and the scene gets a stand-in per part whose
  // primitive is then pointed at the real stream. Plain: Draco's glTF encoder writes the mesh.
  std::vector<std::unique_ptr<draco::Mesh>> meshes;
  std::vector<EncodedPart> part_streams(options.compress ? parts : 0);
  if (options.compress) {
    const unsigned threads =
        static_cast<unsigned>(std::min<size_t>(parts, options.encode_threads ? options.encode_threads : ResolveThreads(0)));
    // One part at a time to whichever thread is free; after a part's exception no other starts.
    ParallelForEach(parts, threads, [&](size_t part, unsigned) {
      auto mesh = MakeDracoPart(in, normals_in, part_of, static_cast<uint8_t>(part), model.joints.size(), slots, lo, hi);
      part_streams[part] = EncodePart(*mesh, options, position_bits);
    });
  }
  for (size_t part = 0; part < parts; ++part) {
    auto mesh = options.compress ? StandIn() : MakeDracoPart(in, normals_in, part_of, 0, model.joints.size(), slots, lo, hi);
    mesh->SetName(kNamePlaceholder);
    if (options.compress) {
      draco::DracoCompressionOptions draco_options;
      draco_options.compression_level = options.compression_level;
      // Draco quantises positions on one grid spanning the largest axis of the bounding box of
      // the attribute's values: every part carries the whole mesh's corners as two values no
      // point uses (MakeDracoPart), so all parts share one grid and a seam vertex decodes to one
      // point in each. (Draco's own grid mode, SetGrid, fails in its glTF encoder 1.5.)
      draco_options.quantization_position.SetQuantizationBits(position_bits);
      draco_options.quantization_bits_normal = options.normal_bits;
      draco_options.quantization_bits_weight = options.weight_bits;  // JOINTS_0 are integers: never quantised
      mesh->SetCompressionEnabled(true);
      mesh->SetCompressionOptions(draco_options);
    }
    meshes.push_back(std::move(mesh));
  }
  computed_normals = {};

  // The scene: root -> [mesh node, joint nodes in the chosen layout].
  draco::Scene scene;
  draco::Material* material = scene.GetMaterialLibrary().MutableMaterial(0);
  material->SetName("skin");
  material->SetColorFactor(draco::Vector4f(0.80f, 0.62f, 0.52f, 1.0f));
  material->SetMetallicFactor(0.0f);
  material->SetRoughnessFactor(0.6f);
  const draco::MeshGroupIndex group = scene.AddMeshGroup();
  scene.GetMeshGroup(group)->SetName(kMeshNamePlaceholder);  // unique names: three.js renames duplicates
  for (auto& mesh : meshes) {
    // One glTF primitive per part; Draco's glTF encoder encodes them one after another.
    const draco::MeshIndex mesh_index = scene.AddMesh(std::move(mesh));
    scene.GetMeshGroup(group)->AddMeshInstance(draco::MeshGroup::MeshInstance(mesh_index, 0));
  }
  meshes.clear();

  const draco::SceneNodeIndex root = scene.AddNode();
  scene.GetNode(root)->SetName(kNamePlaceholder);
  scene.AddRootNodeIndex(root);
  const draco::SceneNodeIndex mesh_node = scene.AddNode();
  scene.GetNode(mesh_node)->SetName(kMeshNamePlaceholder);
  scene.GetNode(mesh_node)->SetMeshGroupIndex(group);
  Link(scene, root, mesh_node);

  std::array<draco::SceneNodeIndex, kJointCount> joint_nodes;
  for (int i = 0; i < kJointCount; ++i) {
    joint_nodes[i] = scene.AddNode();
    scene.GetNode(joint_nodes[i])->SetName(std::string(kJointNames[i]));
  }
  const bool nested = model.layout == SkeletonLayout::Nested;
  for (int i = 0; i < kJointCount; ++i) {
    const int parent = nested ? kJointParents[i] : -1;
    const glm::dmat4 local = parent < 0 ? world[i] : glm::inverse(world[parent]) * world[i];
    scene.GetNode(joint_nodes[i])->SetTrsMatrix(ToTrs(local, model.joints[i].name));
    Link(scene, parent < 0 ? root : joint_nodes[parent], joint_nodes[i]);
  }

  const draco::SkinIndex skin_index = scene.AddSkin();
  draco::Skin* skin = scene.GetSkin(skin_index);
  for (int i = 0; i < kJointCount; ++i) skin->AddJoint(joint_nodes[i]);
  // The skeleton root must be a common ancestor of all joints: the wrist when nested, the root node for WebXR.
  skin->SetJointRoot(nested ? joint_nodes[0] : root);
  draco::NodeAnimationData& ibm = skin->GetInverseBindMatrices();
  ibm.SetType(draco::NodeAnimationData::Type::MAT4);
  ibm.SetCount(kJointCount);
  std::vector<float>* ibm_data = ibm.GetMutableData();
  for (const ModelJoint& j : model.joints) {
    std::array<float, 16> m = j.inverse_bind;
    m[3] = m[7] = m[11] = 0.0f;  // exactly affine, as glTF validators check
    m[15] = 1.0f;
    ibm_data->insert(ibm_data->end(), m.begin(), m.end());
  }
  scene.GetNode(mesh_node)->SetSkinIndex(skin_index);

  draco::GltfEncoder encoder;
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeToBuffer(scene, &buffer);
  if (!status.ok()) Fail("Draco glTF encoder failed: " + status.error_msg_string());

  // Rewrite the JSON chunk: what Draco's scene has no place for.
  const std::span<const uint8_t> encoded(reinterpret_cast<const uint8_t*>(buffer.data()), buffer.size());
  const GlbChunks chunks = ParseGlbContainer(encoded, "Draco glTF encoder output");
  json gltf = json::parse(chunks.json, nullptr, false);
  if (!gltf.is_object() || !gltf.contains("scenes") || gltf["scenes"].empty()) {
    Fail("unexpected JSON from Draco's glTF encoder");
  }
  // The names, as JSON strings: quotes, backslashes and control bytes escaped, nothing spliced.
  int named = 0;
  for (const char* array : {"nodes", "meshes"}) {
    if (!gltf.contains(array) || !gltf[array].is_array()) continue;
    for (json& item : gltf[array]) {
      if (!item.is_object() || !item.contains("name") || !item["name"].is_string()) continue;
      const std::string& n = item["name"].get_ref<const std::string&>();
      if (n == kNamePlaceholder) {
        item["name"] = model.name;
        ++named;
      } else if (n == kMeshNamePlaceholder) {
        item["name"] = model.name + "-mesh";
        ++named;
      }
    }
  }
  if (named < 2) Fail("unexpected JSON from Draco's glTF encoder (the root and mesh nodes are not named)");
  gltf["asset"]["generator"] = "handrig " HANDRIG_VERSION " (Draco " + std::string(draco::kDracoVersion) + ")";
  const size_t scene_number = gltf.value("scene", 0);
  json& gltf_scene = gltf["scenes"].at(scene_number);
  gltf_scene["name"] = model.name;
  if (!extras.empty()) gltf_scene["extras"] = extras;
  if (!options.compress) {
    // Plain buffers: say which views hold vertex data and which indices (validators hint at it).
    json& primitive = gltf["meshes"][0]["primitives"][0];
    auto set_target = [&](int accessor, int target) {
      const json& a = gltf["accessors"][accessor];
      if (a.contains("bufferView")) gltf["bufferViews"][a["bufferView"].get<int>()]["target"] = target;
    };
    for (const auto& [name, accessor] : primitive["attributes"].items())
      set_target(accessor.get<int>(), 34962);            // ARRAY_BUFFER
    set_target(primitive["indices"].get<int>(), 34963);  // ELEMENT_ARRAY_BUFFER
  }
  std::vector<uint8_t> bin(chunks.bin.begin(), chunks.bin.end());
  if (!part_streams.empty()) bin = PointPrimitivesAtParts(gltf, chunks.bin, part_streams);
  size_t draco_bytes = 0;
  if (options.compress) {
    for (const json& primitive : gltf["meshes"][0]["primitives"]) {
      const int view = primitive["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
      draco_bytes += gltf["bufferViews"][view]["byteLength"].get<size_t>();
    }
  }
  std::vector<uint8_t> out = BuildGlbContainer(gltf.dump(), bin);  // CheckModel: all text is valid UTF-8

  if (stats) {
    stats->position_bits = position_bits;
    stats->position_error_bound = position_bound;
    stats->vertex_count = n;
    stats->triangle_count = in.triangle_count();
    // Plain glTF: float3 position + float3 normal + u8x4 joints + float4 weights, u16/u32 indices.
    const size_t index_size = n < 0xFFFF ? 2 : 4;
    stats->raw_bytes = n * (12 + 12 + 4 + 16) + in.indices.size() * index_size;
    stats->draco_bytes = draco_bytes;
    stats->file_bytes = out.size();
    stats->encode_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

GlbWriteStats WriteHandModelGlb(const std::string& path, const HandModel& model, const DracoOptions& options) {
  GlbWriteStats stats;
  const std::vector<uint8_t> bytes = EncodeHandModelGlb(model, options, &stats);
  WriteFileAtomically(path, bytes);
  return stats;
}

}  // namespace handrig::io
