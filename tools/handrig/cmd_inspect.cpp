// `handrig inspect MODEL.glb [--json]`: what is inside a hand model file: mesh, skeleton (hand
// space), sizes raw vs compressed per attribute, and the landmarks/measurements in its extras.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/hand_joints.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/skeleton.h"
#include "io/text/utf8.h"
#include "tools/handrig/commands.h"

namespace handrig::cli {
namespace {

using nlohmann::json;

const char* ComponentName(int component_type) {
  switch (component_type) {
    case 5120: return "i8";
    case 5121: return "u8";
    case 5122: return "i16";
    case 5123: return "u16";
    case 5125: return "u32";
    case 5126: return "f32";
    default: return "?";
  }
}

std::optional<std::array<double, 3>> Point(const json* value) {
  if (!value || !value->is_array() || value->size() != 3) return std::nullopt;
  std::array<double, 3> p;
  for (int k = 0; k < 3; ++k) {
    if (!(*value)[k].is_number()) return std::nullopt;
    p[k] = (*value)[k].get<double>();
  }
  return p;
}

const json* Member(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::string Ratio(size_t raw, long long compressed) {
  if (compressed <= 0) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", double(raw) / double(compressed));
  return text;
}

std::string Point3(const std::optional<std::array<double, 3>>& p) {
  if (!p) return "            -            ";
  char text[64];
  std::snprintf(text, sizeof text, "%8.2f %8.2f %8.2f", (*p)[0], (*p)[1], (*p)[2]);
  return text;
}

struct Inspection {
  std::string path;
  io::HandModel model;
  io::GlbFileInfo info;
  std::vector<glm::dmat4> world;
  std::array<double, 25> bones{};
  json extras;
};

json ToJson(const Inspection& in) {
  json out;
  out["file"] = in.path;
  out["generator"] = in.info.generator;
  out["file_bytes"] = in.info.file_bytes;
  out["json_bytes"] = in.info.json_bytes;
  out["bin_bytes"] = in.info.bin_bytes;
  out["name"] = in.model.name;
  out["vertices"] = in.model.mesh.vertex_count();
  out["triangles"] = in.model.mesh.triangle_count();
  out["primitives"] = in.info.primitive_count;
  out["layout"] = in.model.layout == io::SkeletonLayout::WebXR ? "webxr" : "nested";
  if (in.info.draco) {
    out["draco"] = {{"bytes", in.info.draco_bytes},
                    {"connectivity_bytes", in.info.draco_connectivity_bytes},
                    {"method", in.info.draco_method},
                    {"bitstream_version", in.info.draco_version}};
  } else {
    out["draco"] = nullptr;
  }
  size_t raw = 0;
  json attributes = json::array();
  for (const auto& a : in.info.attributes) {
    raw += a.raw_bytes;
    json item = {{"name", a.name},
                 {"type", a.type},
                 {"component_type", a.component_type},
                 {"count", a.count},
                 {"raw_bytes", a.raw_bytes}};
    item["draco_bytes"] = a.draco_bytes >= 0 ? json(a.draco_bytes) : json(nullptr);
    if (!a.draco_group.empty()) item["draco_group"] = a.draco_group;
    attributes.push_back(item);
  }
  out["attributes"] = attributes;
  out["raw_bytes"] = raw;
  json joints = json::array();
  for (int j = 0; j < kJointCount; ++j) {
    const auto& joint = in.model.joints[j];
    const glm::dvec3 p(in.world[j][3]);
    joints.push_back({{"name", joint.name},
                      {"parent", joint.parent >= 0 ? json(in.model.joints[joint.parent].name) : json(nullptr)},
                      {"position_m", {p.x, p.y, p.z}},
                      {"bone_length_m", j == 0 ? json(nullptr) : json(in.bones[j])}});
  }
  out["joints"] = joints;
  out["extras"] = in.extras;
  return out;
}

void PrintText(const Inspection& in) {
  const io::GlbFileInfo& info = in.info;
  const io::ModelMesh& mesh = in.model.mesh;
  std::printf("%s: %zu bytes (JSON %zu, BIN %zu), generator \"%s\"\n", io::TerminalSafe(in.path).c_str(), info.file_bytes,
              info.json_bytes, info.bin_bytes, io::TerminalSafe(info.generator).c_str());
  std::printf("model \"%s\": %zu vertices, %zu triangles, %d primitive%s, %s joint layout\n", io::TerminalSafe(in.model.name).c_str(),
              mesh.vertex_count(), mesh.triangle_count(), info.primitive_count, info.primitive_count == 1 ? "" : "s",
              in.model.layout == io::SkeletonLayout::WebXR ? "WebXR (siblings)" : "nested");
  if (info.draco) {
    std::printf("KHR_draco_mesh_compression: %s, bitstream %s, %zu bytes\n", info.draco_method.c_str(),
                info.draco_version.c_str(), info.draco_bytes);
  } else {
    std::printf("plain glTF buffers (no Draco compression)\n");
  }

  std::printf("\nsizes           type    comp     count   raw bytes  compressed  ratio\n");
  size_t raw = 0;
  for (const auto& a : info.attributes) {
    raw += a.raw_bytes;
    std::string compressed = a.draco_bytes >= 0 ? std::to_string(a.draco_bytes) : "-";
    if (!a.draco_group.empty()) compressed = "(" + a.draco_group + ") " + compressed;
    std::printf("  %-12s  %-6s  %-4s %9zu  %10zu  %10s  %5s%s\n", a.name.c_str(), a.type.c_str(),
                ComponentName(a.component_type), a.count, a.raw_bytes, compressed.c_str(),
                a.draco_group.empty() ? Ratio(a.raw_bytes, a.draco_bytes).c_str() : "",
                a.name == "indices" && info.draco ? "   (connectivity)" : "");
  }
  const size_t stored = info.draco ? info.draco_bytes : info.bin_bytes;
  std::printf("  %-12s  %-6s  %-4s %9s  %10zu  %10zu  %5s\n", "total", "", "", "", raw, stored,
              Ratio(raw, stored).c_str());

  std::printf("\n  %2s %-36s %-34s %8s %8s %8s  %7s\n", "#", "joint (hand space, mm)", "parent", "x", "y", "z", "bone");
  for (int j = 0; j < kJointCount; ++j) {
    const auto& joint = in.model.joints[j];
    const glm::dvec3 p = glm::dvec3(in.world[j][3]) * 1000.0;
    char bone[16] = "      -";
    if (j > 0) std::snprintf(bone, sizeof bone, "%7.2f", in.bones[j] * 1000.0);
    std::printf("  %2d %-36s %-34s %8.2f %8.2f %8.2f  %s\n", j, joint.name.c_str(),
                joint.parent >= 0 ? in.model.joints[joint.parent].name.c_str() : "-", p.x, p.y, p.z, bone);
  }

  const json& extras = in.extras;
  const json* units = Member(extras, "units");
  const std::string unit = units && units->is_string() ? units->get<std::string>() : "?";
  const json* source = Member(extras, "source");
  const json* hand = Member(extras, "hand");
  std::printf("\nextras: source %s, %s hand, landmark units %s\n",
              source && source->is_string() ? io::TerminalSafe(source->get<std::string>()).c_str() : "-",
              hand && hand->is_string() ? hand->get<std::string>().c_str() : "-", unit.c_str());
  if (const json* fingers = Member(extras, "fingers"); fingers && fingers->is_object()) {
    std::printf("  %-8s %-26s   %-26s   %-26s\n", "finger", "tip", "root (radial)", "root (ulnar)");
    for (auto name : kFingerNames) {
      const json* finger = Member(*fingers, std::string(name).c_str());
      if (!finger) continue;
      const json* roots = Member(*finger, "roots");
      const json* r0 = roots && roots->is_array() && roots->size() == 2 ? &(*roots)[0] : nullptr;
      const json* r1 = roots && roots->is_array() && roots->size() == 2 ? &(*roots)[1] : nullptr;
      std::printf("  %-8s %s   %s   %s\n", std::string(name).c_str(), Point3(Point(Member(*finger, "tip"))).c_str(),
                  Point3(Point(r0)).c_str(), Point3(Point(r1)).c_str());
    }
  } else {
    std::printf("  no finger landmarks\n");
  }
  if (const json* joints = Member(extras, "joints"); joints && joints->is_object()) {
    std::printf("  landmark joints (%s)\n", unit.c_str());
    for (auto name : kJointNames) {
      const std::string n(name);
      std::printf("    %-36s %s\n", n.c_str(), Point3(Point(Member(*joints, n.c_str()))).c_str());
    }
  }
  if (const json* measurements = Member(extras, "measurements_mm"); measurements && measurements->is_object()) {
    std::printf("  measurements (mm)\n");
    for (const auto& [key, value] : measurements->items()) {
      if (value.is_number()) std::printf("    %-20s %8.2f\n", key.c_str(), value.get<double>());
    }
  } else {
    std::printf("  no measurements\n");
  }
}

}  // namespace

void AddInspectCommand(CLI::App& app, Globals& globals) {
  auto* cmd =
      app.add_subcommand("inspect", "show what is inside a hand model (.glb): mesh, skeleton, sizes, landmarks");
  struct Options {
    std::string path;      // the model file
    bool as_json = false;  // --json
  };
  auto options = std::make_shared<Options>();  // owned by the callback, which CLI11 keeps
  cmd->add_option("model", options->path, "the .glb file")->required();
  cmd->add_flag("--json", options->as_json, "print one JSON object instead of tables");
  cmd->callback([&globals, options] {
    Inspection in;
    in.path = options->path;
    in.model = io::ReadHandModelGlb(in.path, &in.info);  // throws io::ModelError: main prints it, exit 1
    in.world = io::HandSpaceJointMatrices(in.model.joints);
    in.bones = io::BoneLengths(in.model.joints);
    in.extras = json::parse(in.model.extras_json, nullptr, false);
    if (in.extras.is_discarded()) in.extras = json::object();
    if (options->as_json) {
      std::printf("%s\n", ToJson(in).dump(2, ' ', false, json::error_handler_t::replace).c_str());
    } else {
      PrintText(in);
    }
    globals.exit_code = 0;
  });
}

}  // namespace handrig::cli
