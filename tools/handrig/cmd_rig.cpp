// `handrig rig SCAN`: scan -> landmarks (the paper's method on the GPU) -> report, figures and,
// with -o, the rigged Draco glTF model.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <future>
#include <memory>

#include <nlohmann/json.hpp>

#include "compute/landmark_finder.h"
#include "io/text/utf8.h"
#include "tools/app/rig_pipeline.h"
#include "tools/handrig/commands.h"
#include "tools/handrig/device.h"

namespace handrig::cli {

using namespace handrig::app;  // the application library this command drives

namespace {

struct RigOptions {
  std::string scan;            // input mesh
  std::string output;          // -o MODEL.glb
  std::string report;          // --report REPORT.json
  std::string figures;         // --figures DIR
  LandmarkOptionNames landmarks;  // --mode, --frame, --units, --hand
  std::string skeleton = "nested";  // --skeleton nested|webxr
  size_t target_vertices = 0;  // --target-vertices N
  std::string weights = "auto";  // --weights auto|gpu|cpu
  std::string compression = "draco";  // --compression draco|none
  std::string keypoints = "webxr";    // --keypoints webxr|openxr|21
};

void RunRig(const RigOptions& o, Globals& globals) {
  if (o.output.empty() && o.report.empty() && o.figures.empty()) {
    spdlog::warn("nothing to write: give -o MODEL.glb, --report REPORT.json and/or --figures DIR");
  }
  // The device (lavapipe loads LLVM and the finder's pipelines) opens while the scan loads: the
  // two are independent and each leaves a core mostly idle. The scan's error, if any, comes first.
  struct Device {
    std::unique_ptr<engine::Context> ctx;
    std::unique_ptr<LandmarkFinder> finder;
  };
  std::future<Device> opening = std::async(std::launch::async, [&globals] {
    Device d;
    d.ctx = OpenDevice(globals);
    d.finder = std::make_unique<LandmarkFinder>(d.ctx.get());
    return d;
  });
  const LoadedScan scan = LoadScan(o.scan);
  spdlog::info("{}: {} vertices, {} triangles ({}, {:.0f} ms)", io::TerminalSafe(o.scan), scan.mesh.vertex_count(),
               scan.mesh.triangle_count(), scan.read.format, scan.load_ms);
  RigRequest request;
  request.scan = o.scan;
  request.model = o.output;
  request.report = o.report;
  request.figures = o.figures;
  request.skeleton = o.skeleton;
  request.target_vertices = o.target_vertices;
  request.weights = o.weights;
  request.compress = o.compression == "draco";
  request.keypoints = *KeypointConventionByName(o.keypoints);  // checked by the option
  request.landmarks = ToLandmarkOptions(o.landmarks);
  request.measure_memory = true;
  const Device device = opening.get();
  const RigResult result = RigLoadedScan(scan, request, device.ctx.get(), *device.finder);
  const LandmarkDiagnostics& d = result.landmarks.diagnostics;
  for (const auto& note : d.notes) spdlog::info("{}", note);
  const HandLandmarks& l = result.landmarks.landmarks;
  spdlog::info("{} hand, units {}, hand length {:.1f} mm, breadth {:.1f} mm, found on {} in {:.0f} ms",
               l.hand == Handedness::Right ? "right" : "left", UnitsName(l.units), l.measurements_mm.at("hand_length"),
               l.measurements_mm.at("hand_breadth"), d.device, result.timings_ms.at("total"));
  if (!o.output.empty()) {
    const io::GlbWriteStats& m = result.model_stats;
    if (request.compress) {
      spdlog::info("model: {} vertices, {} triangles, {:.1f} MB raw -> {:.2f} MB Draco ({:.1f}x), position error <= {:.3f} mm, "
                   "rigged in {:.0f} ms",
                   m.vertex_count, m.triangle_count, m.raw_bytes / 1e6, m.file_bytes / 1e6,
                   double(m.raw_bytes) / double(std::max<size_t>(m.file_bytes, 1)), m.position_error_bound * 1e3,
                   result.timings_ms.at("rig"));
    } else {
      spdlog::info("model: {} vertices, {} triangles, {:.2f} MB plain glTF buffers (no Draco), rigged in {:.0f} ms",
                   m.vertex_count, m.triangle_count, m.file_bytes / 1e6, result.timings_ms.at("rig"));
    }
    if (o.target_vertices > 0) {
      const io::GlbWriteStats& p = result.playback_stats;
      spdlog::info("playback mesh: {} vertices, {} triangles, {:.2f} MB", p.vertex_count, p.triangle_count,
                   p.file_bytes / 1e6);
    }
  }
  for (const auto& file : result.written) spdlog::info("wrote {}", io::TerminalSafe(file));
}

}  // namespace

void AddRigCommand(CLI::App& app, Globals& globals) {
  auto opts = std::make_shared<RigOptions>();
  auto* cmd = app.add_subcommand("rig", "find the landmarks of a hand scan and build its rigged model");
  cmd->add_option("scan", opts->scan, "hand scan: PLY (binary or ASCII), OBJ or STL")->required()->check(CLI::ExistingFile);
  auto* output = cmd->add_option("-o,--output", opts->output, "write the rigged model (glTF 2.0 binary, Draco-compressed unless --compression none)");
  cmd->add_option("--report", opts->report, "write the landmarks report (JSON)");
  cmd->add_option("--figures", opts->figures, "draw the paper's figures from this scan into DIR (PNG)");
  AddLandmarkOptions(*cmd, opts->landmarks);
  cmd->add_option("--skeleton", opts->skeleton,
                  "nested: joints in the WebXR hierarchy; webxr: the flat layout of the WebXR reference hands (three.js XRHandMeshModel)")
      ->check(CLI::IsMember({"nested", "webxr"}))
      ->default_val("nested");
  cmd->add_option("--target-vertices", opts->target_vertices,
                  "also write MODEL.playback.glb, simplified to about N vertices for live playback (needs -o)")
      ->check(CLI::Range(size_t(1000), size_t(100000000)))
      ->needs(output);
  cmd->add_option("--weights", opts->weights,
                  "where the skin weights are computed: gpu (the shader pass), cpu (the multi-threaded job), "
                  "auto (the GPU unless the Vulkan device is a CPU, such as lavapipe)")
      ->check(CLI::IsMember({"auto", "gpu", "cpu"}))
      ->default_val("auto");
  cmd->add_option("--compression", opts->compression,
                  "draco: KHR_draco_mesh_compression; none: plain glTF buffers (for importers without Draco, "
                  "e.g. Debian's Blender); the model and its playback copy")
      ->check(CLI::IsMember({"draco", "none"}))
      ->default_val("draco")
      ->needs(output);
  cmd->add_option("--keypoints", opts->keypoints,
                  "the joints also as another convention's keypoints, in the report and the model's extras: webxr "
                  "(the 25 \"joints\" alone), openxr (26, XR_HAND_JOINT_*: a palm joint first), 21 (MediaPipe, "
                  "OpenPose, FreiHAND: wrist, then per finger CMC/MCP..tip)")
      ->check(CLI::IsMember({"webxr", "openxr", "21"}))
      ->default_val("webxr");
  cmd->callback([opts, &globals] { RunRig(*opts, globals); });
}

}  // namespace handrig::cli
