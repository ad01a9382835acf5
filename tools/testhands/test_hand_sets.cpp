#include "tools/testhands/test_hand_sets.h"

#include <cstdio>
#include <filesystem>
#include <mutex>

namespace handrig::testhands {
namespace {

const char* UnitsTag(Units u) { return UnitsName(u); }

}  // namespace

std::string DefaultMakeHumanObj() { return HANDRIG_MAKEHUMAN_OBJ; }
std::string DefaultIwerPoses() { return HANDRIG_IWER_POSES; }
std::string DefaultWebXRHand(Handedness hand) {
  return std::string(HANDRIG_WEBXR_HAND_DIR) + (hand == Handedness::Right ? "/right.glb" : "/left.glb");
}

std::optional<std::string> MakeHumanUnavailable() {
  if (std::filesystem::exists(DefaultMakeHumanObj())) return std::nullopt;
  return "no " + DefaultMakeHumanObj() +
         ": install assimp-utils and assimp-testmodels (tools/setup.sh) and re-run cmake, which exports "
         "/usr/share/assimp/models/Collada/human.zae with `assimp export`";
}

std::vector<HandSpec> MakeHumanSet() {
  std::vector<HandSpec> out;
  // Tuning part: seeds 1..8. Held back: seeds 101..104 with their own combinations.
  const double forearms[] = {40, 0, 100, 20, 60, 30, 80, 10};
  for (int i = 0; i < 12; ++i) {
    const bool held = i >= 8;
    MakeHumanHandOptions o;
    o.seed = held ? 101 + (i - 8) : 1 + i;
    o.hand = (i % 2) ? Handedness::Left : Handedness::Right;
    o.capped = (i / 2) % 2 == 1;
    o.forearm_mm = held ? 15.0 + 25.0 * (i - 8) : forearms[i];
    o.subdivisions = (i % 5 == 3) ? 4 : 3;
    o.scale = 0.85 + 0.3 * ((i * 5) % 8) / 7.0;
    o.paper_frame = i % 3 == 0;
    o.units = i == 5 ? Units::Metres : i == 10 ? Units::Centimetres : Units::Millimetres;
    char name[128];
    std::snprintf(name, sizeof(name), "%s-%s-f%.0f-x%.2f-L%d-%s-%s-%llu", o.hand == Handedness::Right ? "right" : "left",
                  o.capped ? "capped" : "open", o.forearm_mm, o.scale, o.subdivisions, o.paper_frame ? "paper" : "random",
                  UnitsTag(o.units), static_cast<unsigned long long>(o.seed));
    out.push_back({"makehuman", name, held, o});
  }
  return out;
}

std::vector<HandSpec> IwerSet(size_t vertices) {
  std::vector<HandSpec> out;
  struct Pose {
    const char* name;
    double pinch;
  };
  // Tuning part: the authored poses and a half pinch. Held back: other blends, other seeds.
  const Pose tune_poses[] = {{"relaxed", 0.0}, {"point", 0.0}, {"pinch", 0.0}, {"relaxed", 0.5}};
  const Pose held_poses[] = {{"relaxed", 0.25}, {"point", 0.3}, {"relaxed", 0.75}, {"relaxed", 0.0}};
  for (int i = 0; i < 12; ++i) {
    const bool held = i >= 8;
    const Pose pose = held ? held_poses[i - 8] : tune_poses[i % 4];
    IwerHandOptions o;
    o.pose = pose.name;
    o.pinch = pose.pinch;
    o.seed = held ? 201 + (i - 8) : 11 + i;
    o.hand = (i % 2) ? Handedness::Left : Handedness::Right;
    o.capped = (i / 2) % 2 == 1;
    o.forearm_mm = (i * 40) % 120;  // 0, 40, 80
    o.scale = 0.85 + 0.3 * ((i * 3) % 7) / 6.0;
    o.web_fraction = 0.25 + 0.05 * (i % 4);
    o.paper_frame = i % 3 == 1;
    o.units = i == 7 ? Units::Metres : i == 9 ? Units::Centimetres : Units::Millimetres;
    o.target_vertices = vertices;
    char name[128];
    std::snprintf(name, sizeof(name), "%s%.2f-%s-%s-f%.0f-x%.2f-w%.2f-%s-%s-%llu", pose.name, pose.pinch,
                  o.hand == Handedness::Right ? "right" : "left", o.capped ? "capped" : "open", o.forearm_mm, o.scale,
                  o.web_fraction, o.paper_frame ? "paper" : "random", UnitsTag(o.units),
                  static_cast<unsigned long long>(o.seed));
    out.push_back({"iwer", name, held, o});
  }
  return out;
}

std::vector<HandSpec> WebXRSet() {
  std::vector<HandSpec> out;
  // Tuning part: seeds 301..308. Held back: seeds 401..404 with their own forearms and scales.
  const double forearms[] = {10, 0, -1, 20, 5, 15, -1, 0};
  const double held_forearms[] = {12, -1, 3, 18};
  // Posed by the model's own skin (degrees per finger joint; spread at the MCPs).
  const double flex[] = {0, 0, 0, 0, 10, 20, 30, 15}, spread[] = {0, 0, 0, 0, 5, 0, 8, 10};
  const double held_flex[] = {0, 25, 0, 12}, held_spread[] = {0, 6, 0, 4};
  for (int i = 0; i < 12; ++i) {
    const bool held = i >= 8;
    WebXRHandOptions o;
    o.seed = held ? 401 + (i - 8) : 301 + i;
    o.hand = (i % 2) ? Handedness::Left : Handedness::Right;
    o.forearm_mm = held ? held_forearms[i - 8] : forearms[i];
    o.capped = o.forearm_mm >= 0 && (i / 2) % 2 == 1;
    o.subdivisions = i % 3 == 1 ? 3 : 4;  // ~74k or ~296k vertices
    o.scale = held ? 0.9 + 0.08 * (i - 8) : 0.85 + 0.3 * ((i * 3) % 8) / 7.0;
    o.paper_frame = i % 3 == 0;
    o.units = i == 5 ? Units::Metres : i == 9 ? Units::Centimetres : Units::Millimetres;
    o.flex_deg = held ? held_flex[i - 8] : flex[i];
    o.spread_deg = held ? held_spread[i - 8] : spread[i];
    char pose[48] = "";
    if (o.flex_deg != 0 || o.spread_deg != 0) std::snprintf(pose, sizeof(pose), "-flex%.0f-spread%.0f", o.flex_deg, o.spread_deg);
    char name[160];
    char forearm[32];  // the authored end: "authored" (~22 mm of forearm, closed as modelled)
    std::snprintf(forearm, sizeof(forearm), o.forearm_mm < 0 ? "authored" : o.capped ? "capped-f%.0f" : "open-f%.0f", o.forearm_mm);
    std::snprintf(name, sizeof(name), "%s-%s%s-x%.2f-L%d-%s-%s-%llu", o.hand == Handedness::Right ? "right" : "left", forearm,
                  pose, o.scale, o.subdivisions, o.paper_frame ? "paper" : "random", UnitsTag(o.units),
                  static_cast<unsigned long long>(o.seed));
    out.push_back({"webxr", name, held, o});
  }
  return out;
}

TestHand BuildHand(const HandSpec& spec) {
  static std::mutex mutex;
  static std::optional<io::Mesh> body;
  static std::optional<std::vector<IwerPose>> poses;
  static std::optional<WebXRHandModel> webxr[2];
  TestHand h;
  if (const auto* m = std::get_if<MakeHumanHandOptions>(&spec.options)) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!body) {
        if (auto why = MakeHumanUnavailable()) throw std::runtime_error("MakeHuman set: " + *why);
        body = LoadMakeHumanBody(DefaultMakeHumanObj());
      }
    }
    h = MakeHumanHand(*body, *m);
  } else if (const auto* w = std::get_if<WebXRHandOptions>(&spec.options)) {
    const int side = w->hand == Handedness::Right ? 0 : 1;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!webxr[side]) webxr[side] = LoadWebXRHand(DefaultWebXRHand(w->hand), w->hand);
    }
    h = WebXRHand(*webxr[side], *w);
  } else {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!poses) poses = LoadIwerPoses(DefaultIwerPoses());
    }
    h = IwerHand(*poses, std::get<IwerHandOptions>(spec.options));
  }
  h.name = spec.name;
  h.held_back = spec.held_back;
  return h;
}

}  // namespace handrig::testhands
