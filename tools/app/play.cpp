// `handrig play`: the personal model animated from live sensor samples, skinned on the GPU per
// sample (newest sample wins), with latency statistics, PNG frames and the solved poses.
#include "tools/app/play.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "compute/play/model_pose.h"
#include "compute/play/pose_solver.h"
#include "compute/play/skin_pass.h"
#include "engine/offscreen_renderer.h"
#include "io/can/output_file.h"
#include "io/bvh/take_bvh.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/take_glb.h"
#include "tools/figures/png_file.h"
#include "tools/app/play_session.h"

namespace handrig::app {

namespace {

volatile std::sig_atomic_t g_play_stop = 0;
void StopPlay(int) { g_play_stop = 1; }

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

nlohmann::ordered_json Summary(const std::vector<double>& v) {
  return {{"median", Percentile(v, 0.5)}, {"p99", Percentile(v, 0.99)}, {"max", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())}};
}

// Renders the skinned mesh from a camera fixed on the rest pose's bounding box (hand space).
class FrameWriter {
 public:
  FrameWriter(engine::Context& ctx, const io::HandModel& model, const std::string& dir, int size)
      : dir_(dir), size_(size), renderer_(ctx, {uint32_t(size), uint32_t(size), 4, false}), rgba_(size_t(size) * size * 4) {
    std::filesystem::create_directories(dir_);
    engine::RenderMesh mesh;
    mesh.positions = model.mesh.positions;
    mesh.normals = model.mesh.normals;
    mesh.indices = model.mesh.indices;
    mesh.base_colour = {0.85f, 0.68f, 0.58f, 1.0f};
    renderer_.SetMesh(mesh);
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (size_t i = 0; i < model.mesh.positions.size(); i += 3) {
      const glm::vec3 p(model.mesh.positions[i], model.mesh.positions[i + 1], model.mesh.positions[i + 2]);
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    // A bending finger leaves the rest box: frame the box grown by 15% on every side.
    const glm::vec3 grow = 0.15f * (hi - lo);
    camera_ = engine::FrameBox(lo - grow, hi + grow, glm::vec3(0, -1, 0.25f), glm::vec3(0, 0, 1), size, size,
                               engine::Projection::Orthographic);
  }
  void Write(std::span<const float> positions, std::span<const float> normals, uint64_t index) {
    renderer_.UpdateVertices(positions, normals);
    engine::RenderFrame f;
    f.camera = camera_;
    f.rgba = rgba_;
    renderer_.Render(f);
    figures::Canvas canvas(size_, size_);
    canvas.Blit(rgba_.data(), size_, size_, 0, 0);
    char name[32];
    std::snprintf(name, sizeof name, "frame-%06llu.png", static_cast<unsigned long long>(index));
    figures::WritePngAtomic(canvas.surface(), std::filesystem::path(dir_) / name);
    ++written_;
  }
  uint64_t written() const { return written_; }

 private:
  std::string dir_;
  int size_;
  engine::OffscreenRenderer renderer_;
  engine::Camera camera_;
  std::vector<uint8_t> rgba_;
  uint64_t written_ = 0;
};

// One key of the take: every joint node's local transform (glTF: metres, x y z w), the solved
// hand placed in the transmitter frame by the root.
void AppendKey(const io::HandModel& model, const SolvedPose& p, io::Take& take) {
  const size_t t = take.translations.size(), r = take.rotations.size();
  take.translations.resize(t + 3 * model.joints.size());
  take.rotations.resize(r + 4 * model.joints.size());
  NodeLocalTransforms(model, p.root, p.joints, std::span(take.translations).subspan(t),
                      std::span(take.rotations).subspan(r));
}

nlohmann::json PoseLine(const HandSample& s, const SolvedPose& p, double latency_ms, double solve_skin_ms) {
  auto quat = [](const glm::dquat& q) { return nlohmann::json::array({q.x, q.y, q.z, q.w}); };
  nlohmann::ordered_json j;
  j["sequence"] = s.sequence;
  j["counter"] = s.counter;
  j["latency_ms"] = latency_ms;
  j["solve_skin_ms"] = solve_skin_ms;  // latency minus this: how old the sample was when taken
  j["dropouts"] = p.dropouts;
  const auto& t = p.root.translation;
  j["root"] = {{"p", {t.x, t.y, t.z}}, {"q", quat(p.root.rotation)}};
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (int i = 0; i < kJointCount; ++i) {
    joints.push_back({{"name", std::string(kJointNames[i])},
                      {"q", quat(p.local_rotations[i])},
                      {"flexion_deg", p.angles[i].flexion_deg},
                      {"abduction_deg", p.angles[i].abduction_deg}});
  }
  j["joints"] = joints;
  return j;
}

}  // namespace

void Play(const PlayRequest& a, const DeviceChoice& device) {
  if (a.render_every < 1) throw std::invalid_argument("--render-every must be >= 1");
  if (a.render_size < 16 || a.render_size > 4096) throw std::invalid_argument("--render-size must be 16..4096");
  const SkinMethod method = ParseSkinMethod(a.skinning);
  const io::HandModel model = io::ReadHandModelGlb(a.model);  // throws ModelError, e.g. for a mesh without a skin
  PlaySession session(model, {.source = a.source, .layout = a.layout, .calibrate = a.calibrate, .log_name = "play"});
  const HandSkeleton& skeleton = session.skeleton();
  const SensorLayout& layout = session.layout();
  const PlaySource& source = session.source();

  auto ctx = OpenDevice(device);
  const SkinMesh mesh{model.mesh.positions, model.mesh.normals, model.mesh.joints, model.mesh.weights,
                      static_cast<uint32_t>(model.joints.size())};
  std::unique_ptr<SkinPass> pass;
  std::vector<float> cpu_positions, cpu_normals;
  if (ctx) {
    pass = std::make_unique<SkinPass>(*ctx, method, mesh);
  } else {
    if (!a.render.empty()) throw std::invalid_argument("--render needs a Vulkan device (not --device cpu)");
    cpu_positions.resize(model.mesh.positions.size());
    cpu_normals.resize(model.mesh.normals.size());
  }
  std::unique_ptr<FrameWriter> frames;
  if (!a.render.empty()) frames = std::make_unique<FrameWriter>(*ctx, model, a.render, a.render_size);
  std::unique_ptr<io::OutputFile> poses;
  if (!a.poses.empty()) poses = std::make_unique<io::OutputFile>(a.poses);
  spdlog::info("play: {} ({} vertices, {} hand), layout '{}' ({} sensors), {} skinning on {}, source {}", a.model,
               model.mesh.vertex_count(), skeleton.hand == Handedness::Right ? "right" : "left", layout.name,
               layout.sensors.size(), SkinMethodName(method), ctx ? ctx->info().name : "the CPU", source.description());

  std::vector<glm::mat4> matrices(model.joints.size());
  std::vector<double> latency_ms, skin_ms;
  latency_ms.reserve(1 << 16);
  skin_ms.reserve(1 << 16);
  uint64_t skinned = 0, sensor_dropouts = 0, clamped = 0;
  io::Take take;
  int64_t first_arrival_ns = -1;
  g_play_stop = 0;
  std::signal(SIGINT, StopPlay);
  std::signal(SIGTERM, StopPlay);
  const auto start = std::chrono::steady_clock::now();
  SessionPose solved;
  while (!g_play_stop) {
    if (a.duration > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(a.duration)) break;
    const PlaySession::Step step = session.Next(5, &solved);
    if (step == PlaySession::Step::Ended) break;
    if (step == PlaySession::Step::Idle) continue;
    const HandSample& sample = solved.sample;
    const SolvedPose& pose = solved.pose;
    const auto t0 = solved.solve_start;  // solve + skin time
    SkinMatricesForPose(model, pose.joints, matrices);
    if (pass) {
      pass->Submit(matrices);
      pass->Wait();  // fence signalled: the skinned vertices are ready
    } else {
      SkinOnCpu(method, mesh, matrices, cpu_positions, cpu_normals, 2);
    }
    const int64_t done_ns = io::RealtimeNs();
    skin_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    const double lat = (done_ns - sample.arrival_ns) * 1e-6;
    latency_ms.push_back(lat);
    sensor_dropouts += pose.dropouts;
    clamped += pose.clamped;
    if (poses) poses->Write(PoseLine(sample, pose, lat, skin_ms.back()).dump() + "\n");
    if (!a.record.empty()) {
      if (first_arrival_ns < 0) first_arrival_ns = sample.arrival_ns;
      const float t = static_cast<float>((sample.arrival_ns - first_arrival_ns) * 1e-9);
      if (take.times.empty() || t > take.times.back()) {  // keys must strictly increase
        take.times.push_back(t);
        AppendKey(model, pose, take);
      }
    }
    if (frames && skinned % a.render_every == 0) frames->Write(pass->positions(), pass->normals(), skinned);
    ++skinned;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (poses) poses->Commit();
  if (!a.record.empty()) {
    if (take.times.empty()) throw std::runtime_error("play: nothing was skinned, so there is no take to write to " + a.record);
    if (io::IsBvhPath(a.record)) {
      const io::BvhStats bvh = io::WriteTakeBvh(a.record, model, take);
      spdlog::info("wrote {} (BVH: {} frames of {:.4f} s, 25 joints, mm)", a.record, bvh.frames, bvh.frame_time_s);
      if (bvh.max_time_offset_s > 0.5 * bvh.frame_time_s) {
        spdlog::warn("{}: the samples were unevenly spaced (up to {:.3f} s off a fixed frame time); BVH frames are "
                     "evenly spaced (the .glb take keeps each sample's time)", a.record, bvh.max_time_offset_s);
      }
    } else {
      io::WriteTakeGlb(a.record, model, take, {.compress = a.compression == "draco"});
      spdlog::info("wrote {} ({} keys, {:.2f} s)", a.record, take.times.size(), take.times.back());
    }
  }

  const PlaySourceStats& s = source.stats();
  const io::LinkStats& link = source.link();
  nlohmann::ordered_json j;
  j["model"] = std::filesystem::path(a.model).filename().string();
  j["source"] = source.description();
  j["layout"] = layout.name;
  j["skinning"] = SkinMethodName(method);
  j["calibrated"] = session.calibrated();
  j["device"] = ctx ? ctx->info().name : "cpu";
  j["vertices"] = model.mesh.vertex_count();
  j["samples_in"] = s.samples;
  j["skinned"] = skinned;
  j["skipped"] = s.skipped;
  j["stale"] = s.stale;
  j["incomplete_samples"] = s.incomplete;
  j["log_time_jumps"] = s.time_jumps;
  j["sensor_dropouts"] = sensor_dropouts;
  j["clamped_joint_angles"] = clamped;
  j["frames_rendered"] = frames ? frames->written() : 0;
  j["latency_ms"] = Summary(latency_ms);
  j["solve_skin_ms"] = Summary(skin_ms);
  j["link"] = {{"frames", link.frames},         {"lost", link.lost},     {"duplicated", link.duplicated},
               {"reordered", link.reordered},   {"late", link.late},     {"malformed", link.malformed},
               {"unknown_ids", link.unknown_ids}};
  uint64_t missing = 0;
  for (const SensorMount& m : layout.sensors) missing += link.sensors[m.id].missing;
  j["link"]["sensor_samples_missing"] = missing;
  if (!a.stats.empty()) {
    io::OutputFile out(a.stats);
    out.Write(j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");  // paths hold any byte
    out.Commit();
  }
  spdlog::info("play: {} samples in, {} skinned, {} skipped (newest wins), {} sensor dropouts; latency median {:.3f} "
               "ms, p99 {:.3f} ms, max {:.3f} ms",
               s.samples, skinned, s.skipped, sensor_dropouts, Percentile(latency_ms, 0.5), Percentile(latency_ms, 0.99),
               latency_ms.empty() ? 0.0 : *std::max_element(latency_ms.begin(), latency_ms.end()));
  if (s.samples == 0) throw std::runtime_error("play: no sensor samples of layout '" + layout.name + "' arrived from " + source.description());
}

}  // namespace handrig::app
