#include "compute/landmark_finder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "compute/device_mesh.h"
#include "core/huge_pages.h"
#include "compute/landmark_stages/align.h"
#include "compute/landmark_stages/curled_fingers.h"
#include "compute/landmark_stages/finger_lines.h"
#include "compute/landmark_stages/finger_profiles.h"
#include "compute/landmark_stages/hand_boundary.h"
#include "compute/landmark_stages/joints.h"
#include "compute/landmark_stages/output.h"
#include "compute/landmark_stages/palm_side.h"
#include "compute/landmark_stages/plausibility.h"
#include "compute/landmark_stages/stage_common.h"
#include "compute/landmark_stages/strategy.h"
#include "compute/landmark_stages/tips_and_webs.h"
#include "compute/landmark_stages/wrist.h"
#include "compute/mesh_pieces.h"
#include "compute/moments.h"
#include "core/parallel_for.h"

// The finder runs the stages of compute/landmark_stages/ in order, each a job with explicit
// inputs and outputs; the mode is one strategy table picked here (stages/strategy.h).
namespace handrig {

// The profile pipeline is made on first use: on a CPU device (lavapipe) the finder runs the
// profiles' CPU reference and never needs it.
struct LandmarkFinder::Passes {
  explicit Passes(engine::Context& ctx) : moments(ctx), norm(ctx) {}
  MomentsPass moments;
  HandNormPass norm;
  std::unique_ptr<ProfilePass> profile;
};

LandmarkFinder::LandmarkFinder(engine::Context* ctx) : ctx_(ctx) {
  if (ctx_) passes_ = new Passes(*ctx_);
}

LandmarkFinder::~LandmarkFinder() { delete passes_; }

namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The input checks: a clear refusal for what no stage can use.
void ValidateInput(std::span<const float> positions, std::span<const uint32_t> indices) {
  const size_t n = positions.size() / 3;
  if (positions.size() % 3 != 0 || n == 0) throw HandError("the mesh has no vertices");
  if (n < 2000) {
    throw HandError("the mesh has only " + std::to_string(n) +
                    " vertices: a hand scan for landmark detection needs at least 2000");
  }
  // Over ranges in parallel, each range's first problem kept: the lowest range's is the one a
  // single loop meets first. Each range tests blocks branch-free first and looks for the element
  // only in a block that has one (the clean case runs at memory speed).
  auto first_bad = [](size_t count, auto&& any_bad, auto&& bad) {
    constexpr size_t kBlock = 1024;
    std::vector<size_t> first(ParallelRangeCount(count, 0, 1 << 16), SIZE_MAX);
    ParallelFor(count, 0, [&](size_t b, size_t e, unsigned r) {
      for (size_t block = b; block < e; block += kBlock) {
        const size_t block_end = std::min(e, block + kBlock);
        if (!any_bad(block, block_end)) continue;
        for (size_t i = block; i < block_end; ++i) {
          if (bad(i)) {
            first[r] = i;
            return;
          }
        }
      }
    }, 1 << 16);
    for (size_t f : first) {
      if (f != SIZE_MAX) return f;
    }
    return size_t{SIZE_MAX};
  };
  // Non-finite: all exponent bits set.
  auto non_finite = [&](size_t k) {
    uint32_t bits;
    std::memcpy(&bits, &positions[k], 4);
    return (bits & 0x7f800000u) == 0x7f800000u;
  };
  auto any_non_finite = [&](size_t b, size_t e) {
    uint32_t any = 0;
    for (size_t k = b; k < e; ++k) any |= static_cast<uint32_t>(non_finite(k));
    return any != 0;
  };
  if (const size_t i = first_bad(positions.size(), any_non_finite, non_finite); i != SIZE_MAX) {
    throw HandError("vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
  }
  auto any_beyond = [&](size_t b, size_t e) {
    uint32_t top = 0;
    for (size_t k = b; k < e; ++k) top = std::max(top, indices[k]);
    return top >= n;
  };
  if (const size_t i = first_bad(indices.size(), any_beyond, [&](size_t k) { return indices[k] >= n; }); i != SIZE_MAX) {
    throw HandError("a triangle references vertex " + std::to_string(indices[i]) + " beyond the mesh");
  }
}

// A job the finder filled in itself is malformed only by a bug in the finder.
void Check(const JobCheck& check, const char* stage) {
  if (!check) throw std::logic_error(std::string("landmark finder: malformed ") + stage + " job: " + check.why);
}

// Runs one stage. In paper mode a refusal names the paper's step it came from (docs/method.md,
// "Paper mode"), so a reader of the paper sees which of its steps the scan defeated; a message
// that already names its step is passed on as it is.
template <class Stage>
void RunStage(LandmarkMode mode, const char* paper_step, Stage&& stage) {
  if (mode != LandmarkMode::Paper) return stage();
  try {
    stage();
  } catch (const HandError& e) {
    const std::string what = e.what();
    if (what.rfind("paper ", 0) == 0) throw;
    throw HandError(std::string("paper ") + paper_step + ": " + what);
  }
}

}  // namespace

LandmarkResult LandmarkFinder::Find(std::span<const float> positions, std::span<const uint32_t> indices,
                                    const LandmarkOptions& options) {
  ValidateInput(positions, indices);
  const auto t0 = std::chrono::steady_clock::now();
  // A point cloud has no pieces to tell apart; a mesh is read on its hand alone (mesh_pieces.h).
  if (indices.empty()) return FindOnHand(positions, indices, options);
  const size_t n = positions.size() / 3;
  std::vector<uint8_t> keep;
  size_t pieces = 0, dropped_pieces = 0, flat_pieces = 0, dropped_vertices = 0, loose_vertices = 0;
  const MeshPiecesJob pieces_job{.indices = indices,
                                 .vertex_count = n,
                                 .positions = positions,
                                 .keep = &keep,
                                 .pieces = &pieces,
                                 .dropped_pieces = &dropped_pieces,
                                 .flat_pieces = &flat_pieces,
                                 .dropped_vertices = &dropped_vertices,
                                 .loose_vertices = &loose_vertices};
  Check(pieces_job.Validate(), "mesh pieces");
  pieces_job.Run(options.threads);
  const double pieces_ms = Seconds(t0);
  if (dropped_vertices == 0) {
    LandmarkResult r = FindOnHand(positions, indices, options);
    r.diagnostics.timings_ms.insert(r.diagnostics.timings_ms.begin(), {"pieces", pieces_ms});
    return r;
  }
  if (n - dropped_vertices < 2000) {
    throw HandError("the mesh's largest connected piece has only " + std::to_string(n - dropped_vertices) + " of its " +
                    std::to_string(n) + " vertices (the rest: " + std::to_string(pieces - 1) + " other pieces and " +
                    std::to_string(loose_vertices) + " vertices in no triangle): a hand scan needs at least 2000");
  }
  // The kept vertices in their order, and the triangles among them (a piece is kept whole).
  std::vector<uint32_t> old_of_new, new_of_old(n, kNoVertex);
  old_of_new.reserve(n - dropped_vertices);
  for (size_t v = 0; v < n; ++v) {
    if (keep[v]) {
      new_of_old[v] = static_cast<uint32_t>(old_of_new.size());
      old_of_new.push_back(static_cast<uint32_t>(v));
    }
  }
  std::vector<float> kept_positions(3 * old_of_new.size());
  for (size_t i = 0; i < old_of_new.size(); ++i) {
    std::copy_n(positions.data() + 3 * size_t(old_of_new[i]), 3, kept_positions.data() + 3 * i);
  }
  std::vector<uint32_t> kept_indices;
  kept_indices.reserve(indices.size());
  for (size_t t = 0; t < indices.size(); t += 3) {
    if (!keep[indices[t]]) continue;
    for (int k = 0; k < 3; ++k) kept_indices.push_back(new_of_old[indices[t + k]]);
  }
  const double compact_ms = Seconds(t0);
  LandmarkResult r = FindOnHand(kept_positions, kept_indices, options);
  // Vertex ids back into the input's numbering.
  LandmarkDiagnostics& d = r.diagnostics;
  auto back = [&](uint32_t& v) {
    if (v < old_of_new.size()) v = old_of_new[v];
  };
  for (auto& v : d.tip_vertex) back(v);
  for (auto& rv : d.root_vertex) {
    back(rv[0]);
    back(rv[1]);
  }
  for (auto& v : d.envelope_vertex) back(v);
  d.timings_ms.insert(d.timings_ms.begin(), {"pieces", compact_ms});
  std::string note = "read the hand alone: set aside";
  if (dropped_pieces > 0) {
    note.append(" ").append(std::to_string(dropped_pieces)).append(" of the scan's ").append(std::to_string(pieces));
    note.append(" separate pieces (");
    if (flat_pieces > 0) note.append(std::to_string(flat_pieces)).append(" flat, a support?; ");
    note.append(dropped_pieces > flat_pieces ? "under 1 % of the largest's vertices: scanner debris?" : "no debris");
    note.append(")");
  }
  d.notes.push_back(note.append(": ").append(std::to_string(dropped_vertices)).append(" vertices in all"));
  return r;
}

LandmarkResult LandmarkFinder::FindOnHand(std::span<const float> positions, std::span<const uint32_t> indices,
                                          const LandmarkOptions& options) {
  using namespace stages;
  using Clock = std::chrono::steady_clock;
  LandmarkResult result;
  LandmarkDiagnostics& diag = result.diagnostics;
  diag.device = ctx_ ? ctx_->info().name : "cpu";
  auto time = [&](const char* name, Clock::time_point t) { diag.timings_ms.emplace_back(name, Seconds(t)); };
  const LandmarkStrategy& strategy = StrategyFor(options.mode);
  const auto t0 = Clock::now();
  std::unique_ptr<DeviceMesh> mesh;
  if (ctx_) {
    const auto tu = Clock::now();
    mesh = std::make_unique<DeviceMesh>(*ctx_, positions, options.max_chunk_vertices);
    time("upload", tu);
  }
  StagePasses passes;
  if (passes_) {
    passes.moments = &passes_->moments;
    passes.norm = &passes_->norm;
    // The profile shader bins with workgroup atomics, which a CPU device (lavapipe) runs lane by
    // lane: there its CPU reference (the same job, tested equal) is 6x faster (bench_passes).
    const bool cpu_device = ctx_->info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
    if (!cpu_device || options.profiles_on_cpu_device) {
      if (!passes_->profile) passes_->profile = std::make_unique<ProfilePass>(*ctx_);
      passes.profile = passes_->profile.get();
    }
    passes.mesh = mesh.get();
  }
  passes.threads = options.threads;
  passes.device_ms = &diag.device_ms;

  // The frame, then the wrist (and the frame refitted on the hand alone).
  const auto ta = Clock::now();
  AlignOutput frame;
  const AlignJob align{.positions = positions,
                       .indices = indices,
                       .frame = options.frame,
                       .units = options.units,
                       .passes = &passes,
                       .output = &frame,
                       .notes = &diag.notes};
  Check(align.Validate(), "align");
  RunStage(options.mode, "mode, finding the frame (the paper assumes the scan is in it)", [&] { align.Run(); });
  WristOutput wrist;
  const WristJob wrist_job{.positions = positions,
                           .to_frame = frame.to_frame,
                           .frame = options.frame,
                           .strategy = &strategy,
                           .passes = &passes,
                           .output = &wrist};
  Check(wrist_job.Validate(), "wrist");
  RunStage(options.mode, "step 1.1 (the origin)", [&] { wrist_job.Run(); });
  time("align", ta);

  // The Hand norm and the Hand boundary.
  const auto th = Clock::now();
  // The align stage's boundary pass summed the edges with the same threads, when it ran.
  const double mean_edge = frame.edge_length_sum >= 0 ? MeanEdgeFromSum(frame.edge_length_sum, indices.size() / 3, frame.mm_per_unit)
                                                      : MeanEdgeLength(positions, indices, frame.mm_per_unit, options.threads);
  HandBoundaryOutput boundary;
  const HandBoundaryJob boundary_job{.positions = positions,
                                     .to_frame = wrist.to_frame,
                                     .origin = wrist.origin,
                                     .wrist_z = wrist.wrist_z,
                                     .centroid_x = wrist.centroid.x,
                                     .breadth = wrist.fit.breadth,
                                     .knee_z = wrist.fit.knee_z,
                                     .tip_z = wrist.fit.tip_z,
                                     .mean_edge = mean_edge,
                                     .strategy = &strategy,
                                     .passes = &passes,
                                     .output = &boundary};
  Check(boundary_job.Validate(), "hand boundary");
  RunStage(options.mode, "step 1.3 (the Hand boundary)", [&] { boundary_job.Run(); });
  time("hand_norm", th);

  // Tips and webs, then where each finger's line starts.
  const auto tl = Clock::now();
  // Written whole by FramePositions, whose threads also fault its pages in: not zeroed first.
  const HugeBuffer<float> framed_store(positions.size());
  const std::span<float> framed(framed_store.data(), framed_store.size());
  FramePositions(positions, wrist.to_frame, options.threads, framed);
  TipsAndWebsOutput tips;
  const TipsAndWebsJob tips_job{.framed = framed,
                                .indices = indices,
                                .norms = boundary.norms,
                                .envelope = boundary.envelope,
                                .envelope_vertex = boundary.envelope_vertex,
                                .key = boundary.key,
                                .key_min = boundary.key_min,
                                .key_max = boundary.key_max,
                                .origin = wrist.origin,
                                .wrist_z = wrist.wrist_z,
                                .strategy = &strategy,
                                .output = &tips,
                                .notes = &diag.notes};
  Check(tips_job.Validate(), "tips and webs");
  RunStage(options.mode, "step 1.4 (fingertips and roots on the Hand boundary)", [&] { tips_job.Run(); });
  if (tips.surface_extrema_ms >= 0) diag.timings_ms.emplace_back("surface_extrema", tips.surface_extrema_ms);
  FingerLinesOutput lines;
  const FingerLinesJob lines_job{.framed = framed,
                                 .tips = tips.tips,
                                 .roots = tips.roots,
                                 .strategy = &strategy,
                                 .output = &lines,
                                 .notes = &diag.notes,
                                 .free_parts = &tips.free_parts,
                                 .tip_points = &tips.tip_points};
  Check(lines_job.Validate(), "finger lines");
  RunStage(options.mode, "step 2.1 (each finger's line)", [&] { lines_job.Run(); });
  // A curled finger's Hand-norm maximum is a knuckle: refused by name (curled_fingers.h).
  const CurledFingersJob curled{.framed = framed,
                                .indices = indices,
                                .tips = tips.tips,
                                .roots = lines.roots,
                                .hand_length_mm = 185.0 * wrist.hand_scale,
                                .threads = options.threads};
  Check(curled.Validate(), "curled fingers");
  RunStage(options.mode, "step 2.1 (each finger's line)", [&] { curled.Run(); });
  time("landmarks", tl);

  // Palm side and handedness: the frame may turn 180 degrees about z, and what is in it with it.
  glm::dmat4 to_frame = wrist.to_frame;
  dvec3 centroid = wrist.centroid, origin = wrist.origin;
  std::array<dvec3, 5> bases = lines.bases;
  bool right = true;
  const PalmSideJob palm{.tips = tips.tips,
                         .roots = lines.roots,
                         .hand = options.hand,
                         .frame = options.frame,
                         .framed = framed,
                         .to_frame = &to_frame,
                         .centroid = &centroid,
                         .origin = &origin,
                         .bases = &bases,
                         .boundary = &boundary,
                         .right = &right,
                         .notes = &diag.notes,
                         .threads = options.threads,
                         .tip_points = &tips.tip_points,
                         .more_points = &tips.pinch_index_line};
  Check(palm.Validate(), "palm side");
  RunStage(options.mode, "mode, telling the palm side (the paper assumes it)", [&] { palm.Run(); });

  // Finger boundaries.
  const auto tp = Clock::now();
  FingerProfilesOutput profiles;
  const FingerProfilesJob profiles_job{.positions = positions,
                                       .framed = framed,
                                       .to_frame = to_frame,
                                       .tips = tips.tips,
                                       .roots = lines.roots,
                                       .bases = bases,
                                       .mean_edge = mean_edge,
                                       .strategy = &strategy,
                                       .passes = &passes,
                                       .output = &profiles,
                                       .tip_points = &tips.tip_points};
  Check(profiles_job.Validate(), "finger profiles");
  RunStage(options.mode, "step 2.2 (each finger's Finger boundary)", [&] { profiles_job.Run(); });
  diag.fingers = std::move(profiles.fingers);
  time("finger_profiles", tp);

  // Joints (they write the profiles' joint_s and from_profile).
  const auto tj = Clock::now();
  JointsOutput joints;
  const JointsJob joints_job{.framed = framed,
                             .indices = indices,
                             .fingers = &diag.fingers,
                             .tips = tips.tips,
                             .hand_scale = wrist.hand_scale,
                             .knee_z = wrist.fit.knee_z,
                             .proximal_z = wrist.fit.proximal_z,
                             .axial = &wrist.fit.axial,
                             .strategy = &strategy,
                             .output = &joints,
                             .notes = &diag.notes,
                             .tip_points = &tips.tip_points,
                             .webs = &lines.roots,
                             .free_parts = &tips.free_parts,
                             .fused_thumb_contact = tips.fused_thumb_contact,
                             .pinch_contact = tips.pinch_contact,
                             .pinch_index_line = &tips.pinch_index_line};
  Check(joints_job.Validate(), "joints");
  RunStage(options.mode, "step 2.4 (the finger joints)", [&] { joints_job.Run(); });
  diag.tip_vertex = joints.tips;
  diag.wrist_from_proportions = joints.wrist_from_proportions;
  time("joints", tj);

  const PlausibilityJob plausibility{.joints = &joints.joints,
                                     .wrist = joints.wrist,
                                     .bases = profiles.bases,
                                     .fingers = &diag.fingers,
                                     .strategy = &strategy,
                                     .notes = &diag.notes};
  Check(plausibility.Validate(), "plausibility");
  RunStage(options.mode, "mode, checking the result (after step 2.4)", [&] { plausibility.Run(); });

  const OutputJob output{.framed = framed,
                         .units = frame.units,
                         .right = right,
                         .to_frame = to_frame,
                         .joints = &joints.joints,
                         .wrist = joints.wrist,
                         .wrist_from_proportions = joints.wrist_from_proportions,
                         .roots = lines.roots,
                         .bases = profiles.bases,
                         .fingers = &diag.fingers,
                         .landmarks = &result.landmarks,
                         .uncertainty_mm = &diag.uncertainty_mm};
  Check(output.Validate(), "output");
  output.Run();
  diag.root_vertex = lines.roots;
  diag.to_frame = to_frame;
  diag.mm_per_unit = frame.mm_per_unit;
  diag.origin = origin;
  diag.wrist_z = strategy.remove_forearm ? wrist.wrist_z : wrist.fit.knee_z;
  diag.key = boundary.key;
  diag.key_min = boundary.key_min;
  diag.key_max = boundary.key_max;
  diag.envelope = std::move(boundary.envelope);
  diag.envelope_vertex = std::move(boundary.envelope_vertex);
  time("total", t0);
  return result;
}

}  // namespace handrig
