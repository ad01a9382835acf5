// WriteHandModelGlb / EncodeHandModelGlb: round trips through handrig's reader, measured errors
// after Draco decoding, atomic writes, and clear errors for models that cannot be written.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "io/gltf/glb_container.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/skin_slots.h"
#include "io/gltf/skin_weights.h"
#include "io/gltf/vertex_normals.h"
#include "tests/gltf_test_model.h"

namespace handrig {
namespace {

using io::DracoOptions;
using io::HandModel;
using io::ModelError;
using io::SkeletonLayout;

std::filesystem::path TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("handrig-gltf-writer-" + std::to_string(getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "<no error>";
}

nlohmann::json GltfJson(const std::vector<uint8_t>& glb) {
  const io::GlbChunks chunks = io::ParseGlbContainer(glb, "test");
  return nlohmann::json::parse(chunks.json);
}

void ExpectSameSkeleton(const HandModel& a, const HandModel& b, double tolerance) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  const auto wa = io::HandSpaceJointMatrices(a.joints), wb = io::HandSpaceJointMatrices(b.joints);
  for (size_t j = 0; j < a.joints.size(); ++j) {
    EXPECT_EQ(a.joints[j].name, b.joints[j].name);
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) EXPECT_NEAR(wa[j][c][r], wb[j][c][r], tolerance) << a.joints[j].name;
    }
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(a.joints[j].inverse_bind[k], b.joints[j].inverse_bind[k], tolerance);
  }
}

class DracoRoundTrip : public ::testing::TestWithParam<SkeletonLayout> {};

TEST_P(DracoRoundTrip, DecodedMeshStaysWithinTheErrorBounds) {
  test::TestHandOptions options;
  options.layout = GetParam();
  const HandModel model = test::MakeTestHand(options);
  io::GlbWriteStats stats;
  const std::vector<uint8_t> glb = io::EncodeHandModelGlb(model, {}, &stats);
  const HandModel back = io::DecodeHandModelGlb(glb, "round-trip.glb");

  EXPECT_EQ(back.name, model.name);
  EXPECT_EQ(back.layout, GetParam());
  EXPECT_EQ(nlohmann::json::parse(back.extras_json), nlohmann::json::parse(model.extras_json));
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(back.joints[j].parent, GetParam() == SkeletonLayout::Nested ? kJointParents[j] : -1);
  }
  ExpectSameSkeleton(model, back, 1e-6);

  // Draco reorders vertices: pair them up, then measure every attribute's error.
  ASSERT_EQ(back.mesh.vertex_count(), model.mesh.vertex_count());
  ASSERT_EQ(back.mesh.triangle_count(), model.mesh.triangle_count());
  double max_error = 0;
  const auto match = test::MatchVertices(model.mesh.positions, back.mesh.positions, 2e-4, &max_error);
  ASSERT_EQ(match.size(), model.mesh.vertex_count()) << "decoded vertices do not pair up with the originals";
  EXPECT_LT(max_error, 5e-5) << "largest position error after decoding";
  EXPECT_LE(max_error, stats.position_error_bound);
  EXPECT_GT(stats.position_bits, 8);
  RecordProperty("max_position_error_m", std::to_string(max_error));

  // Compressed files keep each joint in its preferred slot (skin_slots.h), as here.
  std::vector<uint16_t> joints = model.mesh.joints;
  std::vector<float> weights = model.mesh.weights;
  io::CanonicalizeSkinWeights(
      joints, weights, model.mesh.vertex_count(), kJointCount,
      io::PreferredSkinSlots(model.mesh.joints, model.mesh.weights, model.mesh.vertex_count(), kJointCount));
  const double weight_step = 1.0 / ((1 << io::DracoOptions{}.weight_bits) - 1);
  double worst_sum = 0, worst_weight = 0, worst_normal_dot = 1;
  std::vector<float> normals(model.mesh.positions.size());
  io::ComputeVertexNormals(model.mesh.positions, model.mesh.vertex_count(), model.mesh.indices, normals);
  for (size_t v = 0; v < match.size(); ++v) {
    const uint32_t o = match[v];
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      sum += back.mesh.weights[v * 4 + k];
      worst_weight = std::max(worst_weight, std::abs(double(back.mesh.weights[v * 4 + k]) - weights[o * 4 + k]));
      if (weights[o * 4 + k] > 0) {
        EXPECT_EQ(back.mesh.joints[v * 4 + k], joints[o * 4 + k]) << "vertex " << o;
      }
    }
    worst_sum = std::max(worst_sum, std::abs(sum - 1.0));
    double dot = 0;
    for (int k = 0; k < 3; ++k) dot += double(back.mesh.normals[v * 3 + k]) * normals[o * 3 + k];
    worst_normal_dot = std::min(worst_normal_dot, dot);
  }
  EXPECT_LT(worst_sum, 1e-3) << "decoded weight sums";
  EXPECT_LE(worst_weight, weight_step * 0.5 + 1e-6);
  EXPECT_GT(worst_normal_dot, std::cos(1.0 * M_PI / 180.0)) << "normals within 1 degree at the default bits";
  RecordProperty("max_normal_error_deg", std::to_string(std::acos(std::min(1.0, worst_normal_dot)) * 180.0 / M_PI));
  // Triangles survive as the same vertex triples (winding may rotate).
  std::set<std::array<uint32_t, 3>> original, decoded;
  auto canonical = [](std::array<uint32_t, 3> t) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  };
  for (size_t t = 0; t < model.mesh.triangle_count(); ++t) {
    original.insert(
        canonical({model.mesh.indices[t * 3], model.mesh.indices[t * 3 + 1], model.mesh.indices[t * 3 + 2]}));
    decoded.insert(canonical(
        {match[back.mesh.indices[t * 3]], match[back.mesh.indices[t * 3 + 1]], match[back.mesh.indices[t * 3 + 2]]}));
  }
  EXPECT_EQ(original, decoded);

  EXPECT_EQ(stats.file_bytes, glb.size());
  EXPECT_GT(stats.draco_bytes, 0u);
  EXPECT_LT(stats.draco_bytes * 3, stats.raw_bytes) << "Draco should compress the mesh at least 3x";
}

INSTANTIATE_TEST_SUITE_P(Layouts, DracoRoundTrip, ::testing::Values(SkeletonLayout::Nested, SkeletonLayout::WebXR),
                         [](const auto& info) { return info.param == SkeletonLayout::Nested ? "Nested" : "WebXR"; });

// For each decoded vertex the nearest original one (copies allowed, unlike MatchVertices).
std::vector<uint32_t> NearestOriginal(const std::vector<float>& original, const std::vector<float>& decoded, double* max_error) {
  const size_t n = original.size() / 3, m = decoded.size() / 3;
  const double cell = 1e-3;
  std::map<std::array<int64_t, 3>, std::vector<uint32_t>> grid;
  auto key = [&](double x, double y, double z) {
    return std::array<int64_t, 3>{int64_t(std::floor(x / cell)), int64_t(std::floor(y / cell)), int64_t(std::floor(z / cell))};
  };
  for (uint32_t v = 0; v < n; ++v) grid[key(original[3 * v], original[3 * v + 1], original[3 * v + 2])].push_back(v);
  std::vector<uint32_t> nearest(m, ~0u);
  *max_error = 0;
  for (size_t v = 0; v < m; ++v) {
    const auto k = key(decoded[3 * v], decoded[3 * v + 1], decoded[3 * v + 2]);
    double best = 1e30;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (uint32_t o : it->second) {
            double d = 0;
            for (int c = 0; c < 3; ++c) d += (double(original[3 * o + c]) - decoded[3 * v + c]) * (double(original[3 * o + c]) - decoded[3 * v + c]);
            if (d < best) best = d, nearest[v] = o;
          }
        }
      }
    }
    *max_error = std::max(*max_error, std::sqrt(best));
  }
  return nearest;
}

TEST(GltfWriter, LargeMeshesAreStoredInPartsOnOneGrid) {
  test::TestHandOptions options;
  options.rings_per_bone = 14;
  options.segments = 24;
  const HandModel model = test::MakeTestHand(options);
  const size_t n = model.mesh.vertex_count();
  DracoOptions draco;
  draco.max_part_vertices = n / 3 + 1;
  io::GlbWriteStats stats;
  const std::vector<uint8_t> glb = io::EncodeHandModelGlb(model, draco, &stats);
  const nlohmann::json gltf = GltfJson(glb);
  ASSERT_EQ(gltf["meshes"].size(), 1u);
  const nlohmann::json& primitives = gltf["meshes"][0]["primitives"];
  ASSERT_EQ(primitives.size(), 3u);
  size_t stream_bytes = 0;
  for (const nlohmann::json& p : primitives) {
    ASSERT_TRUE(p["extensions"].contains("KHR_draco_mesh_compression")) << p.dump();
    for (const char* a : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"}) EXPECT_TRUE(p["attributes"].contains(a)) << a;
    stream_bytes += gltf["bufferViews"][p["extensions"]["KHR_draco_mesh_compression"]["bufferView"].get<int>()]["byteLength"].get<size_t>();
  }
  EXPECT_EQ(stats.draco_bytes, stream_bytes);
  EXPECT_EQ(stats.vertex_count, n);

  // The reader merges the parts: every triangle once, seam vertices once per part they are in.
  const HandModel back = io::DecodeHandModelGlb(glb, "parts.glb");
  ASSERT_EQ(back.mesh.triangle_count(), model.mesh.triangle_count());
  EXPECT_GT(back.mesh.vertex_count(), n);
  EXPECT_LT(back.mesh.vertex_count(), n + n / 5) << "seams are short: slabs across the longest axis";
  double max_error = 0;
  const std::vector<uint32_t> nearest = NearestOriginal(model.mesh.positions, back.mesh.positions, &max_error);
  EXPECT_LE(max_error, stats.position_error_bound) << "every part keeps the bound";
  // One grid for all parts: the copies of a seam vertex decode to one point (to float rounding)
  // with the same skin, so the merged surface is closed where the parts meet.
  std::map<uint32_t, uint32_t> first_copy;
  size_t copies = 0;
  double worst_seam = 0;
  for (uint32_t v = 0; v < back.mesh.vertex_count(); ++v) {
    const auto [it, inserted] = first_copy.emplace(nearest[v], v);
    if (inserted) continue;
    ++copies;
    const uint32_t u = it->second;
    for (int c = 0; c < 3; ++c) {
      worst_seam = std::max(worst_seam, std::abs(double(back.mesh.positions[3 * u + c]) - back.mesh.positions[3 * v + c]));
    }
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(back.mesh.joints[4 * u + k], back.mesh.joints[4 * v + k]);
      EXPECT_EQ(back.mesh.weights[4 * u + k], back.mesh.weights[4 * v + k]);
    }
  }
  EXPECT_EQ(first_copy.size(), n) << "every original vertex is in the file";
  EXPECT_EQ(copies, back.mesh.vertex_count() - n);
  EXPECT_LT(worst_seam, 1e-6) << "metres between two copies of a seam vertex";

  // The parts are encoded in parallel: the file does not depend on how many threads did it.
  DracoOptions one_thread = draco, four_threads = draco;
  one_thread.encode_threads = 1;
  four_threads.encode_threads = 4;
  EXPECT_EQ(io::EncodeHandModelGlb(model, one_thread), glb);
  EXPECT_EQ(io::EncodeHandModelGlb(model, four_threads), glb);

  // A mesh within the limit stays one primitive.
  draco.max_part_vertices = n;
  EXPECT_EQ(GltfJson(io::EncodeHandModelGlb(model, draco))["meshes"][0]["primitives"].size(), 1u);
}

// Every attribute follows the positions' connectivity (DracoOptions::one_connectivity, Draco's
// split_mesh_on_seams): the same decoded model as Draco's default of a corner table per attribute,
// one part or several, for less encoding work.
TEST(GltfWriter, OneConnectivityDecodesToTheSameModel) {
  test::TestHandOptions options;
  options.rings_per_bone = 14;
  options.segments = 24;
  const HandModel model = test::MakeTestHand(options);
  // One decoded vertex: its position, normal, joints and weights, bit for bit.
  using Vertex = std::array<uint32_t, 14>;
  auto vertices = [](const HandModel& m) {
    std::vector<Vertex> out(m.mesh.vertex_count());
    for (size_t v = 0; v < out.size(); ++v) {
      for (int k = 0; k < 3; ++k) std::memcpy(&out[v][k], &m.mesh.positions[3 * v + k], 4);
      for (int k = 0; k < 3; ++k) std::memcpy(&out[v][3 + k], &m.mesh.normals[3 * v + k], 4);
      for (int k = 0; k < 4; ++k) out[v][6 + k] = m.mesh.joints[4 * v + k];
      for (int k = 0; k < 4; ++k) std::memcpy(&out[v][10 + k], &m.mesh.weights[4 * v + k], 4);
    }
    return out;
  };
  // The triangles as vertex triples (rotated to start at the smallest), sorted.
  auto triangles = [](const HandModel& m, const std::vector<Vertex>& vs) {
    std::vector<std::array<Vertex, 3>> out;
    for (size_t t = 0; t < m.mesh.triangle_count(); ++t) {
      std::array<Vertex, 3> tri = {vs[m.mesh.indices[3 * t]], vs[m.mesh.indices[3 * t + 1]], vs[m.mesh.indices[3 * t + 2]]};
      std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
      out.push_back(tri);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  for (const size_t max_part : {size_t{0}, model.mesh.vertex_count() / 3 + 1}) {
    DracoOptions one, per_attribute;
    one.max_part_vertices = per_attribute.max_part_vertices = max_part;
    per_attribute.one_connectivity = false;
    const std::vector<uint8_t> glb_one = io::EncodeHandModelGlb(model, one);
    const std::vector<uint8_t> glb_per = io::EncodeHandModelGlb(model, per_attribute);
    EXPECT_NE(glb_one, glb_per) << "the two codings differ in their streams";
    EXPECT_EQ(GltfJson(glb_one)["meshes"][0]["primitives"].size(), max_part ? 3u : 1u);
    const HandModel a = io::DecodeHandModelGlb(glb_one, "one.glb");
    const HandModel b = io::DecodeHandModelGlb(glb_per, "per-attribute.glb");
    ASSERT_EQ(a.mesh.vertex_count(), b.mesh.vertex_count()) << max_part;
    ASSERT_EQ(a.mesh.triangle_count(), b.mesh.triangle_count()) << max_part;
    std::vector<Vertex> va = vertices(a), vb = vertices(b);
    EXPECT_EQ(triangles(a, va), triangles(b, vb)) << "the same triangles of the same decoded vertices, " << max_part;
    std::sort(va.begin(), va.end());
    std::sort(vb.begin(), vb.end());
    EXPECT_EQ(va, vb) << max_part;
    ExpectSameSkeleton(a, b, 0.0);
    EXPECT_EQ(a.extras_json, b.extras_json);
  }
}

TEST(GltfWriter, PlainBuffersRoundTripExactly) {
  const HandModel model = test::MakeTestHand();
  DracoOptions options;
  options.compress = false;
  const std::vector<uint8_t> glb = io::EncodeHandModelGlb(model, options);
  const nlohmann::json gltf = GltfJson(glb);
  EXPECT_FALSE(gltf.contains("extensionsUsed"));
  const HandModel back = io::DecodeHandModelGlb(glb, "plain.glb");
  EXPECT_EQ(back.mesh.positions, model.mesh.positions);
  EXPECT_EQ(back.mesh.indices, model.mesh.indices);
  const test::CanonicalSkin skin = test::CanonicalSkinOf(model);
  EXPECT_EQ(back.mesh.joints, skin.joints);
  EXPECT_EQ(back.mesh.weights, skin.weights);
  ExpectSameSkeleton(model, back, 1e-6);
}

TEST(GltfWriter, FileLayoutMatchesTheWebXrReferenceHands) {
  const HandModel model = test::MakeTestHand({.layout = SkeletonLayout::WebXR});
  const nlohmann::json gltf = GltfJson(io::EncodeHandModelGlb(model));
  const auto& nodes = gltf["nodes"];
  const int root = gltf["scenes"][0]["nodes"][0];
  ASSERT_EQ(gltf["scenes"][0]["nodes"].size(), 1u);
  EXPECT_EQ(nodes[root]["name"], model.name);
  EXPECT_FALSE(nodes[root].contains("matrix") || nodes[root].contains("translation") ||
               nodes[root].contains("rotation"));
  // The root's children: the skinned mesh node and all 25 joints, which have no children.
  std::set<std::string> children;
  for (int c : nodes[root]["children"]) {
    children.insert(nodes[c]["name"]);
    EXPECT_FALSE(nodes[c].contains("children")) << nodes[c]["name"];
  }
  EXPECT_EQ(children.size(), 26u);
  for (auto name : kJointNames) EXPECT_TRUE(children.count(std::string(name))) << name;
  EXPECT_TRUE(children.count(model.name + "-mesh"));
  EXPECT_EQ(gltf["skins"][0]["skeleton"], root);
  EXPECT_EQ(gltf["scenes"][0]["extras"]["source"], "synthetic-tubes.ply");
  EXPECT_NE(gltf["asset"]["generator"].get<std::string>().find("handrig"), std::string::npos);
  EXPECT_EQ(gltf["extensionsRequired"], nlohmann::json::array({"KHR_draco_mesh_compression"}));
}

TEST(GltfWriter, NestedLayoutChainsEveryFingerFromTheWrist) {
  const nlohmann::json gltf = GltfJson(io::EncodeHandModelGlb(test::MakeTestHand()));
  const auto& nodes = gltf["nodes"];
  std::map<std::string, std::string> parent_of;
  for (const auto& node : nodes) {
    for (int c : node.value("children", std::vector<int>{})) parent_of[nodes[c]["name"]] = node["name"];
  }
  for (int j = 1; j < kJointCount; ++j) {
    EXPECT_EQ(parent_of[std::string(kJointNames[j])], std::string(kJointNames[kJointParents[j]]));
  }
  EXPECT_EQ(parent_of["wrist"], "test-hand");
  EXPECT_EQ(nodes[gltf["skins"][0]["skeleton"].get<int>()]["name"], "wrist");
}

TEST(GltfWriter, PositionBitsFollowTheRequestedBound) {
  const HandModel model = test::MakeTestHand();
  int previous_bits = 0;
  for (double bound : {1e-4, 5e-5, 5e-6}) {
    DracoOptions options;
    options.max_position_error = bound;
    io::GlbWriteStats stats;
    const HandModel back = io::DecodeHandModelGlb(io::EncodeHandModelGlb(model, options, &stats));
    double max_error = 0;
    const auto match = test::MatchVertices(model.mesh.positions, back.mesh.positions, 4 * bound, &max_error);
    ASSERT_FALSE(match.empty()) << bound;
    EXPECT_LE(max_error, bound) << "bits " << stats.position_bits;
    EXPECT_GT(stats.position_bits, previous_bits);
    previous_bits = stats.position_bits;
  }
}

TEST(GltfWriter, WeightsAreCanonicalisedAndRenormalisedBeforeEncoding) {
  HandModel model = test::MakeTestHand();
  // Vertex 0: unnormalised, duplicate joint, zero weight with a non-zero joint.
  const uint16_t j0[4] = {7, 3, 7, 9};
  const float w0[4] = {0.5f, 0.5f, 0.5f, 0.0f};
  std::copy(j0, j0 + 4, model.mesh.joints.begin());
  std::copy(w0, w0 + 4, model.mesh.weights.begin());
  // Every other vertex scaled by 3: the writer divides by the sum.
  for (size_t i = 4; i < model.mesh.weights.size(); ++i) model.mesh.weights[i] *= 3.0f;
  DracoOptions plain;
  plain.compress = false;
  const HandModel back = io::DecodeHandModelGlb(io::EncodeHandModelGlb(model, plain));
  EXPECT_EQ(back.mesh.joints[0], 7);
  EXPECT_EQ(back.mesh.joints[1], 3);
  EXPECT_EQ(back.mesh.joints[2], 0);
  EXPECT_EQ(back.mesh.joints[3], 0);
  EXPECT_NEAR(back.mesh.weights[0], 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(back.mesh.weights[1], 1.0 / 3.0, 1e-6);
  EXPECT_EQ(back.mesh.weights[2], 0.0f);
  for (size_t v = 0; v < back.mesh.vertex_count(); ++v) {
    const float* w = &back.mesh.weights[v * 4];
    // glTF-Validator adds them in float32 and allows 2e-7 per non-zero weight.
    EXPECT_NEAR(((w[0] + w[1]) + w[2]) + w[3], 1.0f, 1.2e-7f) << "vertex " << v;
  }
  // Compressed, the sums still hold after Draco's 12-bit quantisation.
  const HandModel draco = io::DecodeHandModelGlb(io::EncodeHandModelGlb(model));
  for (size_t v = 0; v < draco.mesh.vertex_count(); ++v) {
    const float* w = &draco.mesh.weights[v * 4];
    EXPECT_NEAR(double(w[0]) + w[1] + w[2] + w[3], 1.0, 1e-3) << "vertex " << v;
  }
}

TEST(GltfWriter, TooFewWeightBitsAreRefused) {
  DracoOptions options;
  options.weight_bits = 8;  // Draco's default: sums drift by up to 4 * 1/510
  const std::string error = ErrorOf([&] { io::EncodeHandModelGlb(test::MakeTestHand(), options); });
  EXPECT_NE(error.find("weight_bits"), std::string::npos) << error;
}

TEST(GltfWriter, MissingNormalsAreComputed) {
  HandModel model = test::MakeTestHand();
  model.mesh.normals.clear();
  DracoOptions plain;
  plain.compress = false;
  const HandModel back = io::DecodeHandModelGlb(io::EncodeHandModelGlb(model, plain));
  ASSERT_EQ(back.mesh.normals.size(), model.mesh.positions.size());
  // Tube normals point away from the bone the vertex wraps (outward, unit length).
  const auto joints = test::TestJointPositions();
  size_t outward = 0;
  for (size_t v = 0; v < back.mesh.vertex_count(); ++v) {
    const glm::dvec3 q(back.mesh.positions[v * 3], back.mesh.positions[v * 3 + 1], back.mesh.positions[v * 3 + 2]);
    const glm::dvec3 n(back.mesh.normals[v * 3], back.mesh.normals[v * 3 + 1], back.mesh.normals[v * 3 + 2]);
    EXPECT_NEAR(glm::length(n), 1.0, 1e-5);
    double nearest = 1e9;
    glm::dvec3 from(0.0);
    for (int j = 1; j < kJointCount; ++j) {
      const glm::dvec3 a = joints[kJointParents[j]], b = joints[j];
      const double t = std::clamp(glm::dot(q - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
      const double d = glm::distance(q, a + t * (b - a));
      if (d < nearest) {
        nearest = d;
        from = a + t * (b - a);
      }
    }
    outward += glm::dot(n, glm::normalize(q - from)) > 0.5;
  }
  // Near the wrist, where the five tubes overlap, the nearest bone can be a neighbour's: 90 %.
  EXPECT_GT(outward, back.mesh.vertex_count() * 90 / 100);
}

TEST(GltfWriter, WritesAtomicallyAndLeavesNoTemporaryFiles) {
  const auto dir = TempDir("atomic");
  const std::string path = (dir / "hand.glb").string();
  const io::GlbWriteStats stats = io::WriteHandModelGlb(path, test::MakeTestHand());
  EXPECT_EQ(std::filesystem::file_size(path), stats.file_bytes);
  // A failing write (invalid model) leaves the existing file as it was, and nothing else.
  HandModel bad = test::MakeTestHand();
  bad.mesh.positions[5] = std::nanf("");
  EXPECT_THROW(io::WriteHandModelGlb(path, bad), ModelError);
  EXPECT_EQ(std::filesystem::file_size(path), stats.file_bytes);
  EXPECT_NO_THROW(io::ReadHandModelGlb(path));
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "hand.glb");
  }
  EXPECT_EQ(files, 1u);
  // An unwritable destination is a clear error.
  const std::string error =
      ErrorOf([&] { io::WriteHandModelGlb((dir / "missing-dir" / "x.glb").string(), test::MakeTestHand()); });
  EXPECT_NE(error.find("missing-dir"), std::string::npos) << error;
}

TEST(GltfWriter, InvalidModelsAreClearErrors) {
  auto error_for = [](auto mutate) {
    HandModel model = test::MakeTestHand();
    mutate(model);
    return ErrorOf([&] { io::EncodeHandModelGlb(model); });
  };
  EXPECT_NE(error_for([](HandModel& m) { m.mesh.positions[7] = INFINITY; }).find("vertex 2"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.mesh.indices[4] = 1u << 30; }).find("triangle 1"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.joints[3].name = "thumb-ip"; }).find("thumb-phalanx-distal"),
            std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.joints.pop_back(); }).find("25"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.joints[4].parent = 99; }).find("parent 99"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.joints[1].parent = 2; }).find("cycle"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.extras_json = "[1, 2"; }).find("extras_json"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.extras_json = "[1, 2]"; }).find("JSON object"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) {
              std::fill(m.mesh.weights.begin() + 8, m.mesh.weights.begin() + 12, 0.0f);
            }).find("vertex 2"),
            std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.mesh.weights[1] = -0.5f; }).find("vertex 0"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.mesh.joints.resize(3); }).find("mesh.joints"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.joints[2].inverse_bind = {}; }).find("inverse_bind"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) {
              m.joints[2].rotation = {0, 0, 0, 2};
            }).find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.name = "wrist"; }).find("collides"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) { m.mesh.indices.clear(); }).find("indices"), std::string::npos);
  EXPECT_NE(error_for([](HandModel& m) {
              for (float& p : m.mesh.positions) p *= 1000.0f;
            }).find("metres"),
            std::string::npos);
}

}  // namespace
}  // namespace handrig
