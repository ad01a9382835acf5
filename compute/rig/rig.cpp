#include "compute/rig/rig.h"

#include <chrono>
#include <future>

#include "compute/rig/hand_model.h"
#include "compute/rig/rig_error.h"
#include "compute/rig/vertex_graph.h"

namespace handrig {

namespace {
using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
}  // namespace

RiggedHand RigHand(engine::Context* ctx, const io::Mesh& scan, const HandLandmarks& landmarks,
                   const RigHandOptions& options) {
  if (scan.vertex_count() == 0 || scan.triangle_count() == 0) throw RigError("rig: the mesh has no triangles");
  RiggedHand r;
  auto t0 = Clock::now();
  r.skeleton = BuildSkeleton(landmarks, options.skeleton);
  std::vector<float> positions = ToModelSpace(r.skeleton, scan.positions);
  const std::vector<SkinBone> bones = MakeSkinBones(r.skeleton, positions, options.bones);
  r.skeleton_ms = Ms(t0);
  // The playback copy's simplification needs only the surface in model space: from here on it runs
  // beside the rest on a thread of its own, with its own copy of the surface (it may outlive this
  // call). Its errors come out of the future.
  if (options.playback_vertices > 0) {
    r.playback_triangles = std::async(std::launch::async, [surface = positions, indices = scan.indices,
                                                           target = options.playback_vertices] {
      return SimplifyTriangles(surface, indices, target);
    });
  }

  t0 = Clock::now();
  SkinWeightsJob job;
  const VertexGraph graph = BuildVertexGraph(positions, scan.indices, job.distance_unit, options.threads);
  r.graph_ms = Ms(t0);

  // The model's normals and its copy of the indices need only the mesh (whose indices the graph
  // has checked): made on a thread of their own while the skin weights run, which leave a core
  // idle in their serial parts (and all of them on a GPU).
  std::future<std::pair<std::vector<float>, std::vector<uint32_t>>> normals_and_indices =
      std::async(std::launch::async, [&] { return std::make_pair(ModelNormals(positions, scan.indices), scan.indices); });

  t0 = Clock::now();
  const size_t n = scan.vertex_count();
  std::vector<uint16_t> joints(4 * n);
  std::vector<float> weights(4 * n);
  job.positions = positions;
  job.graph_offsets = graph.offsets;
  job.graph_edges = graph.neighbours;
  job.bones = bones;
  job.smoothing_iterations = options.smoothing_iterations;
  job.joints = joints;
  job.weights = weights;
  job.stats = &r.weights;
  ScaleSkinWeightsToHand(job, r.skeleton.hand_length_m);
  if (ctx) {
    SkinWeightsPass pass(*ctx);
    pass.Run(job);
  } else {
    job.Run(options.threads);
  }
  r.weights_ms = Ms(t0);

  t0 = Clock::now();
  auto [normals, indices] = normals_and_indices.get();
  r.model = MakeHandModel(r.skeleton, options.layout, std::move(positions), std::move(indices), std::move(joints),
                          std::move(weights), options.name, options.extras_json, std::move(normals));
  r.model_ms = Ms(t0);

  if (options.playback_vertices > 0 && !options.playback_in_background) {
    r.playback = FinishPlaybackModel(r, &r.playback_report);
  }
  return r;
}

namespace {
io::HandModel PlaybackOf(const io::HandModel& full, io::ModelMesh mesh) {
  io::HandModel playback;
  playback.name = full.name + "-playback";
  playback.layout = full.layout;
  playback.joints = full.joints;
  playback.extras_json = full.extras_json;
  playback.mesh = std::move(mesh);
  return playback;
}
}  // namespace

io::HandModel FinishPlaybackModel(RiggedHand& rigged, SimplifyReport* report) {
  if (!rigged.playback_triangles.valid()) throw RigError("rig: no playback simplification was started");
  SimplifiedTriangles triangles = rigged.playback_triangles.get();
  const auto t0 = Clock::now();
  const double simplify_ms = triangles.ms;
  rigged.simplify_sloppy_ms = triangles.sloppy_ms;
  rigged.simplify_pass_ms = triangles.pass_ms;
  io::HandModel playback = PlaybackOf(rigged.model, SkinnedCopy(rigged.model.mesh, std::move(triangles), report));
  rigged.simplify_copy_ms = Ms(t0);
  rigged.simplify_ms = simplify_ms + rigged.simplify_copy_ms;  // its own time, not the wait
  return playback;
}

io::HandModel MakePlaybackModel(const io::HandModel& full, size_t target_vertices, SimplifyReport* report) {
  return PlaybackOf(full, SimplifySkinnedMesh(full.mesh, target_vertices, report));
}

}  // namespace handrig
