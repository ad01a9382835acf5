// Scan + landmarks -> the rigged model: both skeleton layouts, GPU and CPU weights, the playback
// mesh, and the errors a caller sees.
#include "compute/rig/rig.h"

#include <gtest/gtest.h>

#include <cmath>

#include "compute/rig/hand_model.h"
#include "compute/rig/rig_error.h"
#include "tests/rig_test_hands.h"
#include "tests/vulkan_test.h"

namespace handrig {
namespace {

using test::VulkanTest;

void ExpectWellFormed(const io::HandModel& model, io::SkeletonLayout layout) {
  EXPECT_EQ(model.layout, layout);
  ASSERT_EQ(model.joints.size(), size_t{kJointCount});
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(model.joints[j].name, kJointNames[j]);
    EXPECT_EQ(model.joints[j].parent, layout == io::SkeletonLayout::WebXR ? -1 : kJointParents[j]);
  }
  const io::ModelMesh& m = model.mesh;
  const size_t n = m.vertex_count();
  ASSERT_EQ(m.normals.size(), 3 * n);
  ASSERT_EQ(m.joints.size(), 4 * n);
  ASSERT_EQ(m.weights.size(), 4 * n);
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (size_t v = 0; v < n; ++v) {
    const glm::vec3 p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    float sum = 0.0f;
    for (int i = 0; i < 4; ++i) sum += m.weights[4 * v + i];
    ASSERT_NEAR(sum, 1.0f, 1e-6f);
  }
  // Metres, the hand frame: about 9 cm across, from the forearm cut to the middle fingertip along z.
  EXPECT_NEAR(hi.x - lo.x, 0.11, 0.04);
  EXPECT_NEAR(hi.z, 0.185, 0.01);
  EXPECT_LT(lo.z, -0.05);
}

TEST(RigHand, BothLayoutsFromTheSameScan) {
  const synth::GeneratedHand& hand = test::CachedHand(60'000, 5.0, Handedness::Left);
  for (io::SkeletonLayout layout : {io::SkeletonLayout::Nested, io::SkeletonLayout::WebXR}) {
    RigHandOptions o;
    o.layout = layout;
    o.threads = 2;
    o.name = "left";
    const RiggedHand r = RigHand(nullptr, hand.mesh, *hand.truth, o);
    ExpectWellFormed(r.model, layout);
    EXPECT_EQ(r.model.name, "left");
    EXPECT_FALSE(r.playback.has_value());
    EXPECT_EQ(r.model.mesh.indices, hand.mesh.indices);  // the scan's triangles, unchanged
    // Made beside the skin weights: the same bits as computed after them.
    EXPECT_EQ(r.model.mesh.normals, ModelNormals(r.model.mesh.positions, hand.mesh.indices));
  }
}

class RigHandGpuTest : public VulkanTest {};

TEST_F(RigHandGpuTest, GpuWeightsAndAPlaybackMesh) {
  const synth::GeneratedHand& hand = test::CachedHand(60'000);
  RigHandOptions o;
  o.layout = io::SkeletonLayout::WebXR;
  o.playback_vertices = 15'000;
  o.threads = 2;
  const RiggedHand gpu = RigHand(&ctx(), hand.mesh, *hand.truth, o);
  ExpectWellFormed(gpu.model, io::SkeletonLayout::WebXR);
  EXPECT_TRUE(gpu.weights.converged);
  ASSERT_TRUE(gpu.playback.has_value());
  ExpectWellFormed(*gpu.playback, io::SkeletonLayout::WebXR);
  EXPECT_NEAR(static_cast<double>(gpu.playback->mesh.vertex_count()), 15'000.0, 750.0);
  EXPECT_EQ(gpu.playback_report.vertices, gpu.playback->mesh.vertex_count());
  o.playback_vertices = 0;
  const RiggedHand cpu = RigHand(nullptr, hand.mesh, *hand.truth, o);
  EXPECT_EQ(cpu.model.mesh.joints, gpu.model.mesh.joints);
  for (size_t i = 0; i < cpu.model.mesh.weights.size(); ++i) {
    ASSERT_NEAR(cpu.model.mesh.weights[i], gpu.model.mesh.weights[i], 1e-5f);
  }
}

// The playback copy's simplification started with the rig and finished later (what `rig -o
// --target-vertices` does, beside the full model's encoding) is the copy made from the finished
// model, bit for bit.
TEST(RigHand, PlaybackSimplifiedInTheBackgroundIsTheSameCopy) {
  const synth::GeneratedHand& hand = test::CachedHand(60'000);
  RigHandOptions o;
  o.threads = 2;
  o.playback_vertices = 12'000;
  o.playback_in_background = true;
  RiggedHand r = RigHand(nullptr, hand.mesh, *hand.truth, o);
  EXPECT_FALSE(r.playback.has_value());
  ASSERT_TRUE(r.playback_triangles.valid());
  SimplifyReport background_report, serial_report;
  const io::HandModel background = FinishPlaybackModel(r, &background_report);
  const io::HandModel serial = MakePlaybackModel(r.model, o.playback_vertices, &serial_report);
  EXPECT_EQ(background.name, serial.name);
  EXPECT_EQ(background.mesh.positions, serial.mesh.positions);
  EXPECT_EQ(background.mesh.normals, serial.mesh.normals);
  EXPECT_EQ(background.mesh.indices, serial.mesh.indices);
  EXPECT_EQ(background.mesh.joints, serial.mesh.joints);
  EXPECT_EQ(background.mesh.weights, serial.mesh.weights);
  EXPECT_EQ(background_report.source_vertex, serial_report.source_vertex);
  EXPECT_EQ(background_report.passes, serial_report.passes);
  EXPECT_EQ(background_report.error, serial_report.error);
  EXPECT_NEAR(static_cast<double>(background.mesh.vertex_count()), 12'000.0, 600.0);
  EXPECT_GT(r.simplify_ms, 0.0);
  EXPECT_THROW(FinishPlaybackModel(r), RigError) << "a second finish has no simplification to wait for";
  // Without playback_in_background RigHand finishes it itself: the same copy.
  o.playback_in_background = false;
  const RiggedHand direct = RigHand(nullptr, hand.mesh, *hand.truth, o);
  ASSERT_TRUE(direct.playback.has_value());
  EXPECT_EQ(direct.playback->mesh.indices, serial.mesh.indices);
  EXPECT_EQ(direct.playback->mesh.weights, serial.mesh.weights);
}

TEST(RigHand, BadInputsSayWhatIsWrong) {
  const synth::GeneratedHand& hand = test::CachedHand(20'000);
  io::Mesh cloud = hand.mesh;
  cloud.indices.clear();
  EXPECT_THROW(RigHand(nullptr, cloud, *hand.truth, {}), RigError);
  HandLandmarks mirrored = *hand.truth;
  mirrored.to_paper_frame = glm::scale(glm::dmat4(1.0), glm::dvec3(1, 1, -1)) * mirrored.to_paper_frame;
  EXPECT_THROW(RigHand(nullptr, hand.mesh, mirrored, {}), RigError);
  io::Mesh broken = hand.mesh;
  broken.indices[7] = static_cast<uint32_t>(broken.vertex_count() + 3);
  try {
    RigHand(nullptr, broken, *hand.truth, {});
    ADD_FAILURE() << "no error";
  } catch (const RigError& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace handrig
