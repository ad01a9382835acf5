// Automatic skin weights: up to 4 influences per vertex, every vertex weighted, summing to 1,
// each finger segment's skin following its own bone, and no skin shared by fingers that only
// touch. CPU reference (SkinWeightsJob::Run) and GPU pass (SkinWeightsPass) of the same job.
//
// The method, per vertex:
// 1. Seeds: the vertex's nearest bone (Euclidean, to the bone segment) claims it for its group
//    (the palm: wrist and metacarpals; or one finger's phalanges) unless a bone it could touch
//    (another finger's phalanx; for the thumb anything of another finger) is within
//    (1 + ambiguity_margin) x that distance: where fingers touch, the Euclidean answer is
//    ambiguous and the mesh's connectivity must decide.
// 2. Graph distance: for every group, the shortest path along mesh edges from the group's seeds
//    (integer edge lengths, capped at `reach`): exact multi-source Dijkstra on the CPU, in-place
//    relaxation sweeps until nothing changes on the GPU; both give the same integers.
// 3. Weights: effective distance e_b = |p - bone_b| + graph_penalty x (graph distance to b's
//    group); kernel k_b = 1 - smoothstep((e_b - e_min) / blend_width_b), the blend width tied to
//    the bone's skin radius (like bone heat's falloff: a straight joint blends over about one
//    radius each side), faded to 0 as the group's graph distance goes from reach / 2 to reach;
//    the 4 largest, renormalised. Skin reachable from a finger only through another finger's
//    skin (beyond reach) gets none of it.
// 4. Laplacian smoothing on the vertex graph (smoothing_iterations rounds), 4 largest,
//    renormalised.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "compute/rig/skin_bones.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/pipeline.h"
#include "core/job_check.h"

namespace handrig {

inline constexpr uint16_t kUnreached = 0xffff;  // graph distance beyond reach

struct SkinWeightsStats {
  std::array<uint32_t, kMaxSkinGroups> seeds{};  // seed vertices per group
  uint32_t fallback_vertices = 0;  // vertices no group reached (weighted by Euclidean distance alone)
  uint32_t sweeps = 0;             // GPU relaxation sweeps until nothing changed (CPU: 0)
  bool converged = true;           // the GPU sweeps reached the exact distances
  double seed_ms = 0, distance_ms = 0, weights_ms = 0, smooth_ms = 0;  // per stage (GPU: device time; CPU: wall)
  double upload_ms = 0, download_ms = 0;  // GPU host transfers and their wait (wall)
  std::vector<double> sweep_ms;           // GPU: device time of each relaxation sweep
  std::vector<uint32_t> sweep_blocks;     // GPU: blocks of kRelaxBlock vertices each sweep changed
};

struct SkinWeightsJob {
  std::span<const float> positions;        // xyz per vertex, model space (m)
  std::span<const uint32_t> graph_offsets; // vertex graph rows (VertexGraph::offsets), vertex_count + 1
  std::span<const uint32_t> graph_edges;   // vertex graph (VertexGraph::neighbours): neighbour, length per edge
  std::span<const SkinBone> bones;         // 1..kMaxSkinBones bones (MakeSkinBones)
  float distance_unit = 1e-5f;             // metres per graph length unit (the graph's unit)
  bool use_connectivity = true;            // false: Euclidean baseline (no seeds, no graph gating)
  float ambiguity_margin = 0.25f;          // a seed's nearest touching bone must be (1 + margin) x farther
  uint32_t reach = 700;                    // graph distance (units) past a group's seeds where its influence ends, 2..0xfffe
  float graph_penalty = 2.0f;              // effective distance per unit of graph distance from the bone's group
  uint32_t smoothing_iterations = 2;       // Laplacian smoothing rounds on the vertex graph
  float smoothing_alpha = 0.5f;            // per round: w = (1 - alpha) w + alpha x mean of the neighbours' w, 0..1
  std::span<uint16_t> joints;              // out: 4 skin joints per vertex, by decreasing weight (unused: 0)
  std::span<float> weights;                // out: 4 weights per vertex, each >= 0, summing to 1
  std::span<uint16_t> group_distance;      // out, optional: kMaxSkinGroups per vertex, graph distance to each group's seeds (kUnreached beyond reach)
  SkinWeightsStats* stats = nullptr;       // out, optional

  JobCheck Validate() const;
  // CPU reference; threads = 0 uses every core. Throws RigError for an invalid job.
  void Run(unsigned threads = 0) const;
};

// Reach scaled to the hand (7 mm for a hand of 185 mm: past the contact strip of two touching
// fingers, about half a finger radius either side of the contact line).
void ScaleSkinWeightsToHand(SkinWeightsJob& job, double hand_length_m);

// The same job on the GPU. Buffers are kept between runs (large fresh allocations are costly).
class SkinWeightsPass {
 public:
  explicit SkinWeightsPass(engine::Context& ctx);
  // Throws RigError for an invalid job or a mesh the device cannot bind.
  void Run(const SkinWeightsJob& job);
  double last_device_ms() const { return last_device_ms_; }
  uint32_t max_sweeps = 1024;         // relaxation sweeps before giving up on exact convergence
  uint32_t max_chunk_vertices = 0;    // > 0: smaller bindings than the device needs (tests)
  uint32_t max_inner_sweeps = 32;     // relaxation sweeps of a block in one dispatch before it resumes in the next (tests: fewer)

 private:
  engine::Context& ctx_;
  engine::ComputePipeline seed_;
  engine::ComputePipeline active_;
  engine::ComputePipeline relax_;
  engine::ComputePipeline weights_;
  engine::ComputePipeline smooth_;
  engine::StorageBuffer positions_, offsets_, edges_, bones_, distance_, state_[2], flags_, block_graph_, blocks_, args_;
  std::vector<uint32_t> to_new_, to_old_;  // the job's vertex order <-> the spatial order the passes use
  double last_device_ms_ = 0;
};

// Internals shared by the CPU reference and the GPU pass's host side (exposed for tests).
namespace skin_detail {

// One vertex's 4 influences as the shaders store them: joints as bytes (kNoJoint in an unused
// slot), weights 0..2; weight 3 is 1 minus their sum when slot 3 is used (so the sum is 1 by
// construction), else 0. Outputs carry joint 0 with weight 0 in unused slots.
inline constexpr uint32_t kNoJoint = 0xff;
struct SkinState {
  uint32_t joints = 0xffffff00u;
  float w0 = 1.0f, w1 = 0.0f, w2 = 0.0f;
};
float Weight3(const SkinState& s);

// GPU bone layout (std430, 48 bytes), also used by the CPU reference.
struct GpuBone {
  float start_inv_width[4];  // xyz segment start, w 1 / blend width
  float ab_inv_len2[4];      // xyz end - start, w 1 / |end - start|^2 (0 for a point)
  uint32_t info[4];          // joint, group, contact mask, 0
};
std::vector<GpuBone> PackBones(std::span<const SkinBone> bones);

// The relaxation sweeps visit blocks of this many vertices, only those next to a change.
inline constexpr uint32_t kRelaxBlock = 256;

// Vertex chunks for the graph passes: starts on multiples of kRelaxBlock vertices, each chunk's
// edge range within maxStorageBufferRange.
struct GraphChunk {
  uint32_t first = 0, count = 0;  // vertices
  uint32_t edge_base = 0;         // first edge bound (aligned), the binding starts here
  uint32_t edge_end = 0;          // one past the last edge used
};
std::vector<GraphChunk> PlanGraphChunks(std::span<const uint32_t> offsets, uint64_t max_range, uint64_t offset_alignment,
                                        uint32_t max_chunk_vertices = 0);

// Which blocks of kRelaxBlock vertices share an edge: rows (blocks + 1) then the neighbour
// blocks of each (itself excluded), in one array as skin_active reads it.
std::vector<uint32_t> BuildBlockGraph(std::span<const uint32_t> offsets, std::span<const uint32_t> edges);

}  // namespace skin_detail

}  // namespace handrig
