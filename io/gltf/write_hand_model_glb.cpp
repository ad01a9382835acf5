// WriteHandModelGlb: HandModel -> draco::Scene -> draco::GltfEncoder -> JSON chunk rewrite -> file.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <draco/attributes/point_attribute.h>
#include <draco/compression/draco_compression_options.h>
#include <draco/core/draco_version.h>
#include <draco/core/encoder_buffer.h>
#include <draco/io/gltf_encoder.h>
#include <draco/scene/scene.h>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "compute/hand_joints.h"
#include "io/gltf/atomic_file.h"
#include "io/gltf/glb_container.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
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

  // The Draco mesh: one point per vertex, every attribute per point (identity mapping). Draco
  // copies each attribute, so each temporary is dropped as soon as it is added (a 5M-vertex model's
  // temporaries are 200 MB; the encoder's own peak is the process's peak).
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(static_cast<uint32_t>(n));
  AddAttribute(*mesh, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, in.positions.data());
  {
    std::vector<float> normals = in.normals;
    if (normals.empty()) {
      normals.resize(in.positions.size());
      ComputeVertexNormals(in.positions, n, in.indices, normals);
    } else {
      for (size_t v = 0; v < n; ++v) {
        float* p = &normals[v * 3];
        const double len = std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + double(p[2]) * p[2]);
        if (!std::isfinite(len) || len < 1e-6) Fail("vertex " + std::to_string(v) + " has a zero or non-finite normal");
        for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(p[k] / len);
      }
    }
    AddAttribute(*mesh, draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, normals.data());
  }
  {
    // Canonical skin weights (unique joints, sorted, unused slots joint 0, float sums of 1).
    std::vector<uint16_t> joints16 = in.joints;
    std::vector<float> weights = in.weights;
    CanonicalizeSkinWeights(joints16, weights, n, model.joints.size());
    {
      const std::vector<uint8_t> joints8(joints16.begin(), joints16.end());  // 25 joints fit a byte
      joints16 = {};
      AddAttribute(*mesh, draco::GeometryAttribute::JOINTS, 4, draco::DT_UINT8, joints8.data());
    }
    AddAttribute(*mesh, draco::GeometryAttribute::WEIGHTS, 4, draco::DT_FLOAT32, weights.data());
  }
  mesh->SetNumFaces(in.triangle_count());
  for (size_t t = 0; t < in.triangle_count(); ++t) {
    mesh->SetFace(draco::FaceIndex(static_cast<uint32_t>(t)),
                  {draco::PointIndex(in.indices[t * 3]), draco::PointIndex(in.indices[t * 3 + 1]),
                   draco::PointIndex(in.indices[t * 3 + 2])});
  }
  mesh->SetName(kNamePlaceholder);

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
  if (options.compress) {
    // Draco quantises positions on one grid spanning the largest axis of the bounding box.
    position_bits = PositionBits(extent, options.max_position_error, &position_bound);
    draco::DracoCompressionOptions draco_options;
    draco_options.compression_level = options.compression_level;
    draco_options.quantization_position.SetQuantizationBits(position_bits);
    draco_options.quantization_bits_normal = options.normal_bits;
    draco_options.quantization_bits_weight = options.weight_bits;  // JOINTS_0 are integers: never quantised
    mesh->SetCompressionEnabled(true);
    mesh->SetCompressionOptions(draco_options);
  }

  // The scene: root -> [mesh node, joint nodes in the chosen layout].
  draco::Scene scene;
  draco::Material* material = scene.GetMaterialLibrary().MutableMaterial(0);
  material->SetName("skin");
  material->SetColorFactor(draco::Vector4f(0.80f, 0.62f, 0.52f, 1.0f));
  material->SetMetallicFactor(0.0f);
  material->SetRoughnessFactor(0.6f);
  const draco::MeshIndex mesh_index = scene.AddMesh(std::move(mesh));
  const draco::MeshGroupIndex group = scene.AddMeshGroup();
  scene.GetMeshGroup(group)->SetName(kMeshNamePlaceholder);  // unique names: three.js renames duplicates
  scene.GetMeshGroup(group)->AddMeshInstance(draco::MeshGroup::MeshInstance(mesh_index, 0));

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
  size_t draco_bytes = 0;
  if (options.compress) {
    const json& primitive = gltf["meshes"][0]["primitives"][0];
    const int view = primitive["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
    draco_bytes = gltf["bufferViews"][view]["byteLength"];
  }
  std::vector<uint8_t> out = BuildGlbContainer(gltf.dump(), chunks.bin);  // CheckModel: all text is valid UTF-8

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
