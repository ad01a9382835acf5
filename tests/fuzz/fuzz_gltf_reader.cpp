// libFuzzer target: any bytes into DecodeHandModelGlb. Either an io::ModelError, or a HandModel
// that keeps every promise of the reader and survives a write + read round trip unchanged.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <span>
#include <vector>

#include "core/hand_joints.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/gltf/skin_weights.h"
#include "io/gltf/take_glb.h"
#include "tests/fuzz/fuzz_util.h"

using handrig::fuzz::Check;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handrig;
  io::HandModel model;
  try {
    model = io::DecodeHandModelGlb(std::span<const uint8_t>(data, size), "fuzz");
  } catch (const io::ModelError&) {
    return 0;  // rejected cleanly: fine
  }
  // What the reader promises.
  const io::ModelMesh& m = model.mesh;
  const size_t n = m.vertex_count();
  Check(n > 0 && m.positions.size() == n * 3, "positions");
  Check(m.normals.size() == n * 3 && m.joints.size() == n * 4 && m.weights.size() == n * 4, "attribute sizes");
  Check(!m.indices.empty() && m.indices.size() % 3 == 0, "whole triangles");
  for (uint32_t i : m.indices) Check(i < n, "index in range");
  for (float p : m.positions) Check(std::isfinite(p), "finite positions");
  for (size_t v = 0; v < n; ++v) {
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      Check(m.joints[v * 4 + k] < kJointCount, "joint index in range");
      Check(std::isfinite(m.weights[v * 4 + k]) && m.weights[v * 4 + k] >= 0.0f, "weight finite, >= 0");
      sum += m.weights[v * 4 + k];
    }
    Check(std::abs(sum - 1.0) <= io::kReadWeightSumTolerance, "weights normalised");
  }
  Check(model.joints.size() == size_t(kJointCount), "25 joints");
  for (int j = 0; j < kJointCount; ++j) Check(model.joints[j].name == kJointNames[j], "joints in WebXR order");
  const std::vector<glm::dmat4> world = io::HandSpaceJointMatrices(model.joints);

  // Round trip through the writer (plain buffers, so nothing is quantised) and back.
  model.name = "fuzz";
  io::DracoOptions plain;
  plain.compress = false;
  std::vector<uint8_t> again;
  try {
    again = io::EncodeHandModelGlb(model, plain);
  } catch (const io::ModelError& e) {
    std::fprintf(stderr, "writer refused what the reader accepted: %s\n", e.what());
    Check(false, "a model the reader returns can be written");
  }
  const io::HandModel back = io::DecodeHandModelGlb(again, "fuzz round trip");
  Check(back.mesh.positions == m.positions && back.mesh.indices == m.indices, "round trip: same mesh");
  std::vector<uint16_t> joints = m.joints;
  std::vector<float> weights = m.weights;
  io::CanonicalizeSkinWeights(joints, weights, n, kJointCount);
  Check(back.mesh.joints == joints && back.mesh.weights == weights, "round trip: same skin weights");
  const std::vector<glm::dmat4> world_back = io::HandSpaceJointMatrices(back.joints);
  for (int j = 0; j < kJointCount; ++j) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        const double scale = 1.0 + std::abs(world[j][c][r]);
        Check(std::abs(world_back[j][c][r] - world[j][c][r]) <= 1e-5 * scale, "round trip: same joint poses");
      }
    }
  }
  // A take in the same bytes: refused cleanly, or keys that survive a write + read unchanged.
  std::optional<io::Take> take;
  try {
    take = io::DecodeTakeGlb(std::span<const uint8_t>(data, size), model, "fuzz");
  } catch (const io::ModelError&) {
    return 0;
  }
  if (take) {
    const size_t k = take->key_count();
    Check(k > 0 && take->translations.size() == k * kJointCount * 3 && take->rotations.size() == k * kJointCount * 4,
          "take sizes");
    for (size_t i = 1; i < k; ++i) Check(take->times[i] > take->times[i - 1], "take times increase");
    const std::vector<uint8_t> bytes = io::EncodeTakeGlb(model, *take, plain);
    const std::optional<io::Take> again_take = io::DecodeTakeGlb(bytes, io::DecodeHandModelGlb(bytes, "fuzz take"), "fuzz take");
    Check(again_take && again_take->times == take->times && again_take->translations == take->translations &&
              again_take->rotations == take->rotations,
          "take round trip: same keys");
  }
  return 0;
}
