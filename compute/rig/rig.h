// Scan + landmarks -> the rigged personal hand model (and optionally its playback mesh): the
// skeleton, the vertex graph, the skin weights on the GPU (or the CPU reference), the model.
#pragma once

#include <future>
#include <optional>
#include <string>

#include "core/landmarks.h"
#include "compute/rig/simplify.h"
#include "compute/rig/skeleton.h"
#include "compute/rig/skin_bones.h"
#include "compute/rig/skin_weights.h"
#include "engine/context.h"
#include "core/hand_model.h"
#include "core/mesh.h"

namespace handrig {

struct RigHandOptions {
  io::SkeletonLayout layout = io::SkeletonLayout::Nested;  // joint arrangement (--skeleton nested|webxr)
  SkeletonOptions skeleton;                                // joint-frame rules
  SkinBoneOptions bones;                                   // blend widths
  uint32_t smoothing_iterations = 2;                       // weight smoothing rounds
  size_t playback_vertices = 0;                            // > 0: also a playback mesh of about this many vertices
  bool playback_in_background = false;                     // with playback_vertices: return while its simplification
                                                           // still runs (FinishPlaybackModel completes it)
  std::string name = "hand";                               // model name
  std::string extras_json = "{}";                          // stored with the model
  unsigned threads = 0;                                    // CPU threads (0: all)
};

struct RiggedHand {
  Skeleton skeleton;
  io::HandModel model;                    // full resolution
  std::optional<io::HandModel> playback;  // simplified copy (same joints), when asked for
  std::future<SimplifiedTriangles> playback_triangles;  // playback_in_background: its simplification, still running
  SimplifyReport playback_report;
  SkinWeightsStats weights;
  double skeleton_ms = 0, graph_ms = 0, weights_ms = 0, model_ms = 0, simplify_ms = 0;  // wall clock (simplify: its thread's)
  double simplify_sloppy_ms = 0, simplify_copy_ms = 0;  // of simplify_ms: the clustering pre-pass, the skin carried over
  std::vector<double> simplify_pass_ms;                 // and each meshopt_simplify run
};

// ctx == nullptr runs the CPU reference of the skin weights. Throws RigError (bad landmarks or
// mesh) or engine::VulkanError.
RiggedHand RigHand(engine::Context* ctx, const io::Mesh& scan, const HandLandmarks& landmarks,
                   const RigHandOptions& options);

// The playback copy of a rigged model: its mesh simplified to about target_vertices (same joints,
// name + "-playback"). Needs only the finished model, so a caller may run it beside the full
// model's encoding (RigHand runs it itself when RigHandOptions::playback_vertices > 0).
io::HandModel MakePlaybackModel(const io::HandModel& full, size_t target_vertices, SimplifyReport* report = nullptr);

// The playback copy whose simplification RigHand started (playback_in_background: it needs only
// the surface, so it runs from the skeleton on, beside the vertex graph, the skin weights and
// whatever the caller does next): waits for it, then carries the skin over. The same model as
// MakePlaybackModel(rigged.model, playback_vertices). Rethrows the simplification's error.
io::HandModel FinishPlaybackModel(RiggedHand& rigged, SimplifyReport* report = nullptr);

}  // namespace handrig
