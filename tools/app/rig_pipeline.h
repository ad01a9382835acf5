// One scan through handrig: load -> landmarks -> report, figures and rigged model. Shared by
// `handrig rig` (one scan) and `handrig batch` (many, pipelined).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/keypoints.h"
#include "compute/landmark_finder.h"
#include "compute/rig/rig.h"
#include "engine/context.h"
#include "io/gltf/hand_model_glb.h"
#include "core/mesh.h"
#include "io/mesh/mesh_io.h"

namespace handrig::app {

// What to do with one scan.
struct RigRequest {
  std::string scan;                      // input mesh file
  std::string model;                     // -o MODEL.glb ("" = none)
  std::string report;                    // --report REPORT.json ("" = none)
  std::string figures;                   // --figures DIR ("" = none)
  LandmarkOptions landmarks;             // mode, frame, units, hand
  std::string skeleton = "nested";       // nested | webxr
  size_t target_vertices = 0;            // > 0: also MODEL.playback.glb, simplified to about this many vertices
  std::string weights = "auto";          // skin weights on: gpu | cpu | auto (the GPU unless the Vulkan device is a CPU)
  bool compress = true;                  // --compression draco (true) | none: plain glTF buffers, model and playback copy
  KeypointConvention keypoints = KeypointConvention::WebXR;  // --keypoints: also in this order and naming (report and extras)
  std::map<std::string, std::string> report_extras;  // extra top-level report members (JSON text), e.g. the input hash
  bool measure_memory = false;           // the process's peak resident memory per stage into the report (one scan at a time)
};

// A loaded scan (loading is its own stage so callers can overlap it with other scans' work).
struct LoadedScan {
  std::string path;                      // as given
  io::Mesh mesh;                         // validated mesh
  io::MeshReadReport read;               // what the reader saw
  double load_ms = 0;                    // wall time to load
};

// What came out.
struct RigResult {
  LandmarkResult landmarks;              // landmarks and diagnostics
  std::vector<std::string> written;      // files written (atomically)
  io::GlbWriteStats model_stats;         // the model's sizes and quantisation (-o)
  io::GlbWriteStats playback_stats;      // the playback copy's (-o with target_vertices)
  std::map<std::string, double> timings_ms;  // per stage, including load and writing
  std::map<std::string, double> peak_rss_mb;  // per stage, when measured (RigRequest::measure_memory)
};

// Between the two stages: what the device found and built.
struct RigWork {
  RigResult result;                      // landmarks, timings and figures so far
  std::optional<RiggedHand> rigged;      // the rig, when a model was asked for
};

// Where each joint came from, indexed by Joint: "cross-section" or "proportions" (wrist),
// "finger boundary" (the Finger boundary's extrema), "webs" (finger MCPs), "proportions"
// (anatomical proportions) or "surface" (tips). The report's and the model's joint_sources.
std::array<const char*, kJointCount> JointSources(const LandmarkDiagnostics& diagnostics);

// Loads and validates the scan; throws io::FormatError or HandError (no triangles).
LoadedScan LoadScan(const std::string& path);

// The device stage: landmarks, the rig (skin weights) and the figures (mesh views rendered).
// ctx == nullptr runs the CPU references. Writes only the figures.
RigWork AnalyseScan(const LoadedScan& scan, const RigRequest& request, engine::Context* ctx, LandmarkFinder& finder);

// The CPU stage: Draco encoding, then the model files and, last, the report (atomic writes).
RigResult FinishScan(const LoadedScan& scan, const RigRequest& request, RigWork work);

// AnalyseScan then FinishScan: landmarks, then every requested output.
RigResult RigLoadedScan(const LoadedScan& scan, const RigRequest& request, engine::Context* ctx,
                        LandmarkFinder& finder);

}  // namespace handrig::app
