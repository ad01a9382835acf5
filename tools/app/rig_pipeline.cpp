#include "tools/app/rig_pipeline.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include <optional>

#include "compute/rig/rig.h"
#include "compute/rig/skeleton.h"
#include "io/gltf/hand_model_glb.h"
#include "io/report/report.h"
#include "io/text/utf8.h"
#include "tools/figures/figures.h"
#include "tools/app/peak_memory.h"
#include "core/atomic_file.h"

namespace handrig::app {

namespace {
double Ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The landmarks report; the same JSON travels in the model's extras.
io::LandmarksReport MakeReport(const LoadedScan& scan, const RigRequest& request, const RigResult& result) {
  const LandmarkDiagnostics& d = result.landmarks.diagnostics;
  io::LandmarksReport report;
  report.landmarks = result.landmarks.landmarks;
  report.frame = "input";
  report.device = d.device;
  report.timings_ms = result.timings_ms;
  report.peak_rss_mb = result.peak_rss_mb;
  report.keypoints = request.keypoints;
  nlohmann::json extras;
  extras["source"] = io::ValidUtf8(std::filesystem::path(scan.path).filename().string());  // JSON text is UTF-8
  extras["mode"] = request.landmarks.mode == LandmarkMode::Paper ? "paper" : "default";
  extras["frame_choice"] = request.landmarks.frame == FrameChoice::Paper ? "paper" : "auto";
  extras["mesh"] = {{"vertices", scan.mesh.vertex_count()}, {"triangles", scan.mesh.triangle_count()},
                    {"format", scan.read.format}};
  extras["notes"] = d.notes;
  nlohmann::json device_ms = nlohmann::json::object();
  for (const auto& [name, ms] : d.device_ms) device_ms[name] = ms;
  extras["device_ms"] = device_ms;
  nlohmann::json sources = nlohmann::json::object();
  const std::array<const char*, kJointCount> from = JointSources(d);
  for (int j = 0; j < kJointCount; ++j) sources[std::string(kJointNames[j])] = from[j];
  extras["joint_sources"] = sources;
  // One standard deviation per joint that its source allows (docs/method.md), mm.
  nlohmann::json uncertainty = nlohmann::json::object();
  for (int j = 0; j < kJointCount; ++j) uncertainty[std::string(kJointNames[j])] = std::round(d.uncertainty_mm[j] * 10.0) / 10.0;
  extras["joint_uncertainty_mm"] = uncertainty;
  for (const auto& [key, json_text] : request.report_extras) extras[key] = nlohmann::json::parse(json_text);
  report.extras_json = extras.dump();
  return report;
}

// MODEL.glb -> MODEL.playback.glb (the simplified copy for live playback).
std::string PlaybackPath(const std::string& model) {
  std::filesystem::path p(model);
  const std::string stem = p.extension() == ".glb" ? p.stem().string() : p.filename().string();
  return (p.parent_path() / (stem + ".playback.glb")).string();
}
}  // namespace

std::array<const char*, kJointCount> JointSources(const LandmarkDiagnostics& d) {
  std::array<const char*, kJointCount> sources{};
  sources[0] = d.wrist_from_proportions ? "proportions" : "cross-section";
  for (int f = 0; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    const auto& from = d.fingers[f].from_profile;
    if (f == 0) {
      sources[first] = "proportions";
      sources[first + 1] = from[1] ? "finger boundary" : "proportions";
      sources[first + 2] = from[2] ? "finger boundary" : "proportions";
    } else {
      sources[first] = "proportions";
      sources[first + 1] = d.fingers[f].mcp_from_webs >= 0.5 ? "webs" : "proportions";
      sources[first + 2] = from[1] ? "finger boundary" : "proportions";
      sources[first + 3] = from[2] ? "finger boundary" : "proportions";
    }
    sources[FingerTipJoint(static_cast<Finger>(f))] = "surface";
  }
  return sources;
}

LoadedScan LoadScan(const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadedScan scan;
  scan.path = path;
  scan.mesh = io::LoadMesh(path, &scan.read);
  scan.load_ms = Ms(t0);
  if (scan.mesh.triangle_count() == 0) {
    throw HandError(path + " has no faces: handrig needs a triangle mesh (a scan's surface), not a point cloud");
  }
  return scan;
}

RigWork AnalyseScan(const LoadedScan& scan, const RigRequest& request, engine::Context* ctx, LandmarkFinder& finder) {
  RigWork work;
  RigResult& result = work.result;
  result.timings_ms["load"] = scan.load_ms;
  const auto mark = [&](const char* stage) {
    if (request.measure_memory) result.peak_rss_mb[stage] = TakePeakRssMb();
  };
  mark("start");  // from the process's start: loading the scan, opening the device
  result.landmarks = finder.Find(scan.mesh.positions, scan.mesh.indices, request.landmarks);
  mark("landmarks");
  for (const auto& [name, ms] : result.landmarks.diagnostics.timings_ms) result.timings_ms[name] = ms;
  if (!request.model.empty()) {
    // lavapipe runs "GPU" passes on the same cores as the CPU reference, slower (bench_rig:
    // about 0.15-0.25x); the native multi-threaded job is the faster use of a CPU device.
    engine::Context* weights_ctx = ctx;
    if (request.weights == "cpu" ||
        (request.weights == "auto" && ctx && ctx->info().type == VK_PHYSICAL_DEVICE_TYPE_CPU)) {
      weights_ctx = nullptr;
    }
    result.landmarks.diagnostics.notes.push_back(
        weights_ctx ? "skin weights computed on " + ctx->info().name
        : ctx       ? "skin weights computed by the CPU job (" + ctx->info().name +
                    " is a CPU device, where the native job is faster; --weights gpu runs the shader pass)"
                    : "skin weights computed by the CPU job");
    RigHandOptions options;
    options.layout = request.skeleton == "webxr" ? io::SkeletonLayout::WebXR : io::SkeletonLayout::Nested;
    // The playback copy's simplification starts with the rig and runs beside it and the full
    // model's Draco encoding; FinishScan completes and encodes it.
    options.playback_vertices = request.target_vertices;
    options.playback_in_background = true;
    options.name = io::ValidUtf8(std::filesystem::path(scan.path).stem().string());  // as extras["source"]
    options.extras_json = io::ReportToJson(MakeReport(scan, request, result));
    const auto t0 = std::chrono::steady_clock::now();
    work.rigged = RigHand(weights_ctx, scan.mesh, result.landmarks.landmarks, options);
    result.timings_ms["rig"] = Ms(t0);
    result.timings_ms["rig_skeleton"] = work.rigged->skeleton_ms;
    result.timings_ms["rig_graph"] = work.rigged->graph_ms;
    result.timings_ms["rig_weights"] = work.rigged->weights_ms;
    mark("rig");
  } else {
    // The skeleton's checks on the landmarks, as `rig -o` runs them: with or without a model,
    // `rig` accepts and refuses the same scans.
    (void)BuildSkeleton(result.landmarks.landmarks);
  }
  if (!request.figures.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& figure :
         figures::WriteFigures(request.figures, scan.mesh.positions, scan.mesh.indices, result.landmarks, ctx)) {
      result.written.push_back(figure.path.string());
    }
    result.timings_ms["figures"] = Ms(t0);
    mark("figures");
  }
  return work;
}

RigResult FinishScan(const LoadedScan& scan, const RigRequest& request, RigWork work) {
  RigResult result = std::move(work.result);
  if (work.rigged) {
    // Both encodings before either file: a failure leaves neither. The playback copy (its
    // simplification, started by the rig, then the skin carried over and its own encode) runs on
    // a second thread beside the full model's encode.
    auto t0 = std::chrono::steady_clock::now();
    std::vector<uint8_t> playback;
    double simplify_wait_ms = 0, playback_encode_ms = 0;
    std::exception_ptr playback_error;
    std::thread side;
    if (request.target_vertices > 0) {
      side = std::thread([&] {
        try {
          const auto s0 = std::chrono::steady_clock::now();
          const io::HandModel copy = FinishPlaybackModel(*work.rigged);
          simplify_wait_ms = Ms(s0);
          const auto e0 = std::chrono::steady_clock::now();
          playback = io::EncodeHandModelGlb(copy, {.compress = request.compress}, &result.playback_stats);
          playback_encode_ms = Ms(e0);
        } catch (...) {
          playback_error = std::current_exception();
        }
      });
    }
    std::vector<uint8_t> model;
    std::exception_ptr model_error;
    try {
      model = io::EncodeHandModelGlb(work.rigged->model, {.compress = request.compress}, &result.model_stats);
    } catch (...) {
      model_error = std::current_exception();
    }
    result.timings_ms["encode_full"] = Ms(t0);
    if (side.joinable()) side.join();
    if (model_error) std::rethrow_exception(model_error);
    if (playback_error) std::rethrow_exception(playback_error);
    const double simplify_ms = work.rigged->simplify_ms;
    const double simplify_sloppy_ms = work.rigged->simplify_sloppy_ms, simplify_copy_ms = work.rigged->simplify_copy_ms;
    const std::vector<double> simplify_pass_ms = work.rigged->simplify_pass_ms;
    work.rigged.reset();  // the rig's arrays are no longer needed (a 5M-vertex rig is large)
    result.timings_ms["encode_model"] = Ms(t0);
    if (request.target_vertices > 0) {
      // The simplification's own time (from the rig on), and how long the encode stage's second
      // thread still waited for the playback copy (the simplification's rest, the skin carried over).
      result.timings_ms["rig_simplify"] = simplify_ms;
      // Of which: the clustering pre-pass (large scans), each meshopt_simplify run, the skin carried over.
      if (simplify_sloppy_ms > 0) result.timings_ms["rig_simplify_sloppy"] = simplify_sloppy_ms;
      for (size_t i = 0; i < simplify_pass_ms.size(); ++i)
        result.timings_ms["rig_simplify_pass" + std::to_string(i + 1)] = simplify_pass_ms[i];
      result.timings_ms["rig_simplify_copy"] = simplify_copy_ms;
      result.timings_ms["wait_playback"] = simplify_wait_ms;
      result.timings_ms["encode_playback"] = playback_encode_ms;
    }
    if (request.measure_memory) result.peak_rss_mb["encode"] = TakePeakRssMb();
    t0 = std::chrono::steady_clock::now();
    util::WriteFileAtomically(request.model, model);
    result.written.push_back(request.model);
    if (!playback.empty()) {
      const std::string path = PlaybackPath(request.model);
      try {
        util::WriteFileAtomically(path, playback);
      } catch (...) {
        // All or nothing per scan: no model without its playback copy (ENOSPC on the second file).
        std::error_code ec;
        std::filesystem::remove(request.model, ec);
        throw;
      }
      result.written.push_back(path);
    }
    result.timings_ms["write_model"] = Ms(t0);
  }
  // The report last: its presence says every other output of the scan is complete.
  if (!request.report.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    io::WriteReportJson(request.report, MakeReport(scan, request, result));
    result.timings_ms["write_report"] = Ms(t0);
    result.written.push_back(request.report);
  }
  return result;
}

RigResult RigLoadedScan(const LoadedScan& scan, const RigRequest& request, engine::Context* ctx,
                        LandmarkFinder& finder) {
  return FinishScan(scan, request, AnalyseScan(scan, request, ctx, finder));
}

}  // namespace handrig::app
