// --compression none|draco and `handrig convert`: the same model and take with plain glTF buffers
// or Draco, through the library and the CLI; hostile input to convert.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "core/hand_joints.h"
#include "io/gltf/glb_container.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/skin_weights.h"
#include "io/gltf/take_glb.h"
#include "tests/cli_run.h"
#include "tests/gltf_test_model.h"

namespace handrig {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::CommandRun;

std::vector<uint8_t> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), {});
}
void WriteBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}
json GltfJson(const std::vector<uint8_t>& glb) { return json::parse(io::ParseGlbContainer(glb, "test").json); }

// No trace of Draco: neither declared nor used by a primitive.
void ExpectPlain(const std::vector<uint8_t>& glb) {
  const json gltf = GltfJson(glb);
  EXPECT_FALSE(gltf.contains("extensionsUsed")) << gltf["extensionsUsed"].dump();
  EXPECT_FALSE(gltf.contains("extensionsRequired")) << gltf["extensionsRequired"].dump();
  for (const json& p : gltf["meshes"][0]["primitives"]) {
    EXPECT_FALSE(p.contains("extensions")) << p.dump();
    // glTF 2.0 skins: JOINTS_0 unsigned byte/short, WEIGHTS_0 float.
    const int joints = gltf["accessors"][p["attributes"]["JOINTS_0"].get<int>()]["componentType"];
    EXPECT_TRUE(joints == 5121 || joints == 5123) << joints;
    EXPECT_EQ(gltf["accessors"][p["attributes"]["WEIGHTS_0"].get<int>()]["componentType"], 5126);
  }
}
void ExpectDraco(const std::vector<uint8_t>& glb) {
  const json gltf = GltfJson(glb);
  EXPECT_EQ(gltf["extensionsRequired"], json::array({"KHR_draco_mesh_compression"}));
  for (const json& p : gltf["meshes"][0]["primitives"]) EXPECT_TRUE(p["extensions"].contains("KHR_draco_mesh_compression"));
}

void ExpectSameSkeleton(const io::HandModel& a, const io::HandModel& b) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  EXPECT_EQ(a.layout, b.layout);
  const auto wa = io::HandSpaceJointMatrices(a.joints), wb = io::HandSpaceJointMatrices(b.joints);
  for (size_t j = 0; j < a.joints.size(); ++j) {
    EXPECT_EQ(a.joints[j].name, b.joints[j].name);
    EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) EXPECT_NEAR(wa[j][c][r], wb[j][c][r], 1e-6) << a.joints[j].name;
    }
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(a.joints[j].inverse_bind[k], b.joints[j].inverse_bind[k], 1e-6);
  }
}

// A take of the test hand: every joint's local rotation turned a little more at each key.
io::Take MakeTake(const io::HandModel& model, size_t keys) {
  io::Take take;
  take.name = "wave";
  const size_t joints = model.joints.size();
  for (size_t i = 0; i < keys; ++i) {
    take.times.push_back(float(i) / 30.0f);
    for (size_t j = 0; j < joints; ++j) {
      const auto& t = model.joints[j].translation;
      const auto& r = model.joints[j].rotation;
      const glm::dquat rest(r[3], r[0], r[1], r[2]);
      const glm::dquat q = glm::normalize(rest * glm::angleAxis(0.02 * double(i) * double(j % 5), glm::dvec3(1, 0, 0)));
      take.translations.insert(take.translations.end(), {t[0], t[1], t[2] + 0.001f * float(i)});
      take.rotations.insert(take.rotations.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
    }
  }
  return take;
}

void ExpectSameTake(const io::Take& a, const io::Take& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.times, b.times);
  EXPECT_EQ(a.translations, b.translations);
  EXPECT_EQ(a.rotations, b.rotations);
}

class GltfConvert : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("handrig-convert-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static CommandRun Handrig(const std::string& args) { return test::RunHandrig(args); }
  // No output and no temporary file of the atomic writer left in `dir`.
  static void ExpectNothingWritten(const fs::path& dir, const std::string& name) {
    EXPECT_FALSE(fs::exists(dir / name));
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
  static fs::path dir_;
};
fs::path GltfConvert::dir_;

TEST_F(GltfConvert, TakesReadBackExactlyWithEitherCompression) {
  for (const bool compress : {true, false}) {
    SCOPED_TRACE(compress ? "draco" : "none");
    const io::HandModel model = test::MakeTestHand();
    const io::Take take = MakeTake(model, 12);
    const std::vector<uint8_t> glb = io::EncodeTakeGlb(model, take, {.compress = compress});
    compress ? ExpectDraco(glb) : ExpectPlain(glb);
    const io::HandModel back = io::DecodeHandModelGlb(glb, "take.glb");
    const std::optional<io::Take> read = io::DecodeTakeGlb(glb, back, "take.glb");
    ASSERT_TRUE(read.has_value());
    ExpectSameTake(take, *read);
    // A model has no take.
    const std::vector<uint8_t> plain = io::EncodeHandModelGlb(model, {.compress = compress});
    EXPECT_FALSE(io::DecodeTakeGlb(plain, io::DecodeHandModelGlb(plain), "model.glb").has_value());
  }
}

TEST_F(GltfConvert, DracoToNoneToDracoKeepsSkeletonSkinExtrasAndTake) {
  for (const auto layout : {io::SkeletonLayout::Nested, io::SkeletonLayout::WebXR}) {
    SCOPED_TRACE(layout == io::SkeletonLayout::Nested ? "nested" : "webxr");
    const io::HandModel model = test::MakeTestHand({.layout = layout});
    const io::Take take = MakeTake(model, 8);
    const fs::path draco = dir_ / "take.glb", none = dir_ / "take-none.glb", again = dir_ / "take-again.glb";
    io::WriteTakeGlb(draco.string(), model, take);
    CommandRun r = Handrig("convert " + draco.string() + " -o " + none.string() + " --compression none");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("take of 8 keys"), std::string::npos) << r.output;
    r = Handrig("convert " + none.string() + " -o " + again.string() + " --compression draco");
    ASSERT_EQ(r.code, 0) << r.output;
    const std::vector<uint8_t> draco_bytes = ReadBytes(draco), none_bytes = ReadBytes(none), again_bytes = ReadBytes(again);
    ExpectDraco(draco_bytes);
    ExpectPlain(none_bytes);
    ExpectDraco(again_bytes);
    EXPECT_GT(none_bytes.size(), draco_bytes.size() * 2) << "plain buffers are larger";

    // draco -> none is lossless: the plain file holds exactly what the Draco file decodes to.
    const io::HandModel a = io::ReadHandModelGlb(draco.string()), b = io::ReadHandModelGlb(none.string());
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(json::parse(b.extras_json), json::parse(a.extras_json));
    EXPECT_EQ(json::parse(b.extras_json)["source"], "synthetic-tubes.ply");
    EXPECT_EQ(b.mesh.positions, a.mesh.positions);
    EXPECT_EQ(b.mesh.indices, a.mesh.indices);
    // Normals and weights are renormalised by the writer: a float rounding at most.
    ASSERT_EQ(b.mesh.normals.size(), a.mesh.normals.size());
    for (size_t i = 0; i < a.mesh.normals.size(); ++i) ASSERT_NEAR(b.mesh.normals[i], a.mesh.normals[i], 1e-6) << i;
    // Weights canonicalised again (slots sorted by weight in plain files), renormalised in float.
    std::vector<uint16_t> joints = a.mesh.joints;
    std::vector<float> weights = a.mesh.weights;
    io::CanonicalizeSkinWeights(joints, weights, a.mesh.vertex_count(), kJointCount);
    EXPECT_EQ(b.mesh.joints, joints);
    for (size_t i = 0; i < weights.size(); ++i) ASSERT_NEAR(b.mesh.weights[i], weights[i], 1e-6) << i;
    ExpectSameSkeleton(a, b);
    ExpectSameTake(take, *io::DecodeTakeGlb(none_bytes, b, none.string()));

    // none -> draco: within the quantisation bounds of the plain file, same skeleton, extras, take.
    const io::HandModel c = io::ReadHandModelGlb(again.string());
    ExpectSameSkeleton(b, c);
    EXPECT_EQ(json::parse(c.extras_json), json::parse(b.extras_json));
    ExpectSameTake(take, *io::DecodeTakeGlb(again_bytes, c, again.string()));
    ASSERT_EQ(c.mesh.vertex_count(), b.mesh.vertex_count());
    ASSERT_EQ(c.mesh.triangle_count(), b.mesh.triangle_count());
    double max_error = 0;
    const auto match = test::MatchVertices(b.mesh.positions, c.mesh.positions, 2e-4, &max_error);
    ASSERT_EQ(match.size(), c.mesh.vertex_count()) << "the re-encoded vertices pair up with the plain file's";
    EXPECT_LT(max_error, 5e-5);
    for (size_t v = 0; v < match.size(); ++v) {
      float w[kJointCount] = {}, u[kJointCount] = {};
      for (int k = 0; k < 4; ++k) {
        w[c.mesh.joints[v * 4 + k]] += c.mesh.weights[v * 4 + k];
        u[b.mesh.joints[match[v] * 4 + k]] += b.mesh.weights[match[v] * 4 + k];
      }
      for (int j = 0; j < kJointCount; ++j) ASSERT_NEAR(w[j], u[j], 1e-3) << "vertex " << v << " joint " << j;
    }
  }
}

TEST_F(GltfConvert, NoneIsLosslessAgainstTheModelInMemory) {
  const io::HandModel model = test::MakeTestHand({.layout = io::SkeletonLayout::WebXR});
  const fs::path none = dir_ / "model-none.glb", draco = dir_ / "model-draco.glb", back = dir_ / "model-back.glb";
  io::WriteHandModelGlb(none.string(), model, {.compress = false});
  const io::HandModel read = io::ReadHandModelGlb(none.string());
  EXPECT_EQ(read.mesh.positions, model.mesh.positions);
  EXPECT_EQ(read.mesh.indices, model.mesh.indices);
  const test::CanonicalSkin skin = test::CanonicalSkinOf(model);
  EXPECT_EQ(read.mesh.joints, skin.joints);
  EXPECT_EQ(read.mesh.weights, skin.weights);
  // none -> none through the CLI changes nothing but the bytes' author: the same model again.
  ASSERT_EQ(Handrig("convert " + none.string() + " -o " + back.string() + " --compression none").code, 0);
  const io::HandModel again = io::ReadHandModelGlb(back.string());
  EXPECT_EQ(again.mesh.positions, read.mesh.positions);
  EXPECT_EQ(again.mesh.joints, read.mesh.joints);
  ASSERT_EQ(again.mesh.weights.size(), read.mesh.weights.size());
  for (size_t i = 0; i < read.mesh.weights.size(); ++i) ASSERT_NEAR(again.mesh.weights[i], read.mesh.weights[i], 1e-6) << i;
  EXPECT_EQ(again.extras_json, read.extras_json);
  EXPECT_FALSE(io::DecodeTakeGlb(ReadBytes(back), again, back.string()).has_value());
  // Converting in place is safe: the input is read whole before the atomic write.
  ASSERT_EQ(Handrig("convert " + back.string() + " -o " + back.string() + " --compression draco").code, 0);
  ExpectDraco(ReadBytes(back));
}

TEST_F(GltfConvert, HostileInputFailsCleanlyWithoutOutput) {
  const fs::path out_dir = dir_ / "hostile";
  fs::create_directories(out_dir);
  const fs::path good = dir_ / "good-take.glb";
  const io::HandModel model = test::MakeTestHand();
  io::WriteTakeGlb(good.string(), model, MakeTake(model, 4));
  const std::vector<uint8_t> bytes = ReadBytes(good);
  auto convert = [&](const fs::path& in, const fs::path& out, const std::string& extra = " --compression none") {
    return Handrig("convert '" + in.string() + "' -o '" + out.string() + "'" + extra);
  };

  // A missing input file.
  CommandRun r = convert(dir_ / "missing.glb", out_dir / "out.glb");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("missing.glb: cannot open"), std::string::npos) << r.output;
  ExpectNothingWritten(out_dir, "out.glb");
  // Truncated, and bytes that are no glb at all.
  std::vector<uint8_t> truncated(bytes.begin(), bytes.begin() + std::ptrdiff_t(bytes.size() / 2));
  WriteBytes(dir_ / "truncated.glb", truncated);
  r = convert(dir_ / "truncated.glb", out_dir / "out.glb");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("truncated.glb"), std::string::npos) << r.output;
  ExpectNothingWritten(out_dir, "out.glb");
  WriteBytes(dir_ / "text.glb", std::vector<uint8_t>{'h', 'e', 'l', 'l', 'o', ' ', 'g', 'l', 't', 'f', '!', '\n'});
  r = convert(dir_ / "text.glb", out_dir / "out.glb");
  EXPECT_EQ(r.code, 1) << r.output;
  ExpectNothingWritten(out_dir, "out.glb");
  // Corrupt Draco stream: its bytes flipped in the middle.
  {
    std::vector<uint8_t> flipped = bytes;
    const io::GlbChunks c = io::ParseGlbContainer(bytes, "good");
    const size_t bin_at = size_t(c.bin.data() - bytes.data());
    for (size_t i = bin_at + 64; i < bin_at + 512 && i < flipped.size(); ++i) flipped[i] ^= 0x5a;
    WriteBytes(dir_ / "flipped.glb", flipped);
    r = convert(dir_ / "flipped.glb", out_dir / "out.glb");
    EXPECT_NE(r.code, 0) << r.output;
    EXPECT_NE(r.code, -1) << "no crash";
    ExpectNothingWritten(out_dir, "out.glb");
  }
  // A take whose animation lies about its data: each case a clear message naming the JSON path.
  const io::GlbChunks c = io::ParseGlbContainer(bytes, "good");
  const json gltf = json::parse(c.json);
  const int times = gltf["animations"][0]["samplers"][0]["input"];
  struct Case {
    const char* name;
    std::function<void(json&)> change;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"count", [&](json& g) { g["accessors"][times]["count"] = 1u << 30; }, "needs more bytes than bufferView"},
      // (the model reader checks every buffer view first)
      {"view", [&](json& g) { g["bufferViews"].back()["byteLength"] = 1u << 30; }, "but buffer 0 has"},
      {"sampler", [](json& g) { g["animations"][0]["channels"][0]["sampler"] = 999; }, "channels[0].sampler"},
      {"node", [](json& g) { g["animations"][0]["channels"][0]["target"]["node"] = -1; }, "target.node"},
      {"path", [](json& g) { g["animations"][0]["channels"][0]["target"]["path"] = "scale"; }, "'scale' is not supported"},
      {"step", [](json& g) { g["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE"; }, "only LINEAR"},
      {"type", [&](json& g) { g["accessors"][times]["componentType"] = 5123; }, "floats (5126)"},
      {"twice", [](json& g) { g["animations"][0]["channels"][1] = g["animations"][0]["channels"][0]; }, "a second time"},
      {"not-a-joint",
       [](json& g) {
         g["animations"][0]["channels"][0]["target"]["node"] = g["scenes"][0]["nodes"][0];  // the root node
       },
       "is not a skin joint"},
      {"named-like-a-joint",
       [](json& g) {
         g["nodes"].push_back({{"name", "wrist"}});  // not in the skin: not the wrist
         g["animations"][0]["channels"][0]["target"]["node"] = g["nodes"].size() - 1;
       },
       "is not a skin joint"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    json changed = gltf;
    k.change(changed);
    WriteBytes(dir_ / "lying.glb", io::BuildGlbContainer(changed.dump(), c.bin));
    r = convert(dir_ / "lying.glb", out_dir / "out.glb");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find(k.message), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(k.name == std::string("view") ? "lying.glb: bufferViews[" : "lying.glb: take: "),
              std::string::npos) << r.output;
    ExpectNothingWritten(out_dir, "out.glb");
  }
  // A key time that goes back.
  {
    std::vector<uint8_t> bin(c.bin.begin(), c.bin.end());
    const int view = gltf["accessors"][times]["bufferView"];
    const size_t at = gltf["bufferViews"][view].value("byteOffset", size_t{0}) + gltf["accessors"][times].value("byteOffset", size_t{0});
    const float back = -1.0f;
    std::memcpy(&bin[at + 8], &back, 4);
    WriteBytes(dir_ / "backwards.glb", io::BuildGlbContainer(c.json, bin));
    r = convert(dir_ / "backwards.glb", out_dir / "out.glb");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("key times must increase (key 2)"), std::string::npos) << r.output;
    ExpectNothingWritten(out_dir, "out.glb");
  }
  // A joint at the reader's 10 m limit (found by fuzz_gltf_reader): read, but encoded again it
  // rounds past the limit; convert refuses rather than write a file handrig cannot read.
  {
    const fs::path edge = fs::path(HANDRIG_SOURCE_DIR) / "tests/data/joint-at-10m-from-its-parent.glb";
    ASSERT_NO_THROW(io::ReadHandModelGlb(edge.string()));
    r = convert(edge, out_dir / "out.glb");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("would not read back, nothing written"), std::string::npos) << r.output;
    ExpectNothingWritten(out_dir, "out.glb");
  }
  // The output's folder does not exist; the output is a folder.
  r = convert(good, dir_ / "no-such-dir" / "out.glb");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no-such-dir"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "no-such-dir"));
  r = convert(good, out_dir);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(fs::is_directory(out_dir));
  ExpectNothingWritten(out_dir, "out.glb");
  // An existing output stays as it was when the input is bad.
  WriteBytes(out_dir / "keep.glb", bytes);
  r = convert(dir_ / "truncated.glb", out_dir / "keep.glb");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_EQ(ReadBytes(out_dir / "keep.glb"), bytes);
  // Usage errors exit 2: no --compression, an unknown one, no -o.
  EXPECT_EQ(convert(good, out_dir / "out.glb", "").code, 2);
  EXPECT_EQ(convert(good, out_dir / "out.glb", " --compression zip").code, 2);
  EXPECT_EQ(Handrig("convert " + good.string() + " --compression none").code, 2);
  ExpectNothingWritten(out_dir, "out.glb");
}

// convert TAKE.glb -o TAKE.bvh refuses takes BVH cannot carry, and leaves no file: NaN keys,
// zero frames, stretching bones.
TEST_F(GltfConvert, HostileTakesToBvhFailCleanlyWithoutOutput) {
  const fs::path out_dir = dir_ / "hostile-bvh";
  fs::create_directories(out_dir);
  const io::HandModel model = test::MakeTestHand();
  const fs::path stretching = dir_ / "stretching-take.glb";
  io::WriteTakeGlb(stretching.string(), model, MakeTake(model, 4), {.compress = false});  // bones grow 1 mm a key
  auto convert = [&](const fs::path& in) { return Handrig("convert '" + in.string() + "' -o '" + (out_dir / "take.bvh").string() + "'"); };
  CommandRun r = convert(stretching);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("stretching-take.glb: BVH: key 1: joint"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("a stretching bone; nothing written"), std::string::npos) << r.output;
  ExpectNothingWritten(out_dir, "take.bvh");

  const std::vector<uint8_t> bytes = ReadBytes(stretching);
  const io::GlbChunks c = io::ParseGlbContainer(bytes, "take");
  const json gltf = json::parse(c.json);
  // A NaN in the last rotation key.
  {
    const json& sampler = gltf["animations"][0]["samplers"][1];
    const json& accessor = gltf["accessors"][sampler["output"].get<int>()];
    const size_t at = gltf["bufferViews"][accessor["bufferView"].get<int>()].value("byteOffset", size_t{0}) +
                      accessor.value("byteOffset", size_t{0}) + (accessor["count"].get<size_t>() - 1) * 16;
    std::vector<uint8_t> bin(c.bin.begin(), c.bin.end());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&bin[at], &nan, 4);
    WriteBytes(dir_ / "nan-take.glb", io::BuildGlbContainer(c.json, bin));
    r = convert(dir_ / "nan-take.glb");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("nan-take.glb"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("finite"), std::string::npos) << r.output;
    ExpectNothingWritten(out_dir, "take.bvh");
  }
  // Zero frames: every animation accessor empty.
  {
    json changed = gltf;
    for (const json& sampler : changed["animations"][0]["samplers"]) {
      for (const char* end : {"input", "output"}) {
        json& a = changed["accessors"][sampler[end].get<int>()];
        a["count"] = 0;
        a.erase("min");
        a.erase("max");
      }
    }
    WriteBytes(dir_ / "empty-take.glb", io::BuildGlbContainer(changed.dump(), c.bin));
    r = convert(dir_ / "empty-take.glb");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("empty-take.glb"), std::string::npos) << r.output;
    ExpectNothingWritten(out_dir, "take.bvh");
    EXPECT_NE(r.output.find("count: is missing or 0"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace handrig
