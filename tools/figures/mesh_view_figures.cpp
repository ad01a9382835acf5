// Figures 4 and 5: the scan seen from the palm and from the back of the hand (orthographic, at
// one scale, fingers up), with the landmarks on top: tips and roots in red (Figure 4), joints in
// green plus tips and roots in red (Figure 5). Drawn by engine::OffscreenRenderer on a Vulkan
// device, else by the CPU rasteriser; labels, titles and scale bars by cairo.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>

#include "engine/offscreen_renderer.h"
#include "tools/figures/cpu_rasteriser.h"
#include "tools/figures/figure_data.h"
#include "core/vertex_normals.h"

namespace handrig::figures {

namespace {

struct View {
  const char* title;
  glm::vec3 forward;  // view direction
};
// Paper frame: y points out of the back of the hand, z towards the fingertips.
constexpr View kViews[2] = {{"Palmar view", {0, 1, 0}}, {"Dorsal view", {0, -1, 0}}};

struct Landmark {
  glm::dvec3 point;   // paper frame
  std::string label;  // for DrawnMarker
  std::string kind;   // tip, root, joint
  Rgb colour;
  float radius;       // pixels
};

glm::vec4 Vec4(Rgb c) { return {float(c.r), float(c.g), float(c.b), 1.0f}; }

}  // namespace

std::vector<FigureFile> DrawMeshViewFigures(const FigureData& data, const std::filesystem::path& figure4,
                                            const std::filesystem::path& figure5, engine::Context* ctx,
                                            const FigureOptions& options) {
  const size_t n = data.paper.size();
  std::vector<float> positions(3 * n), normals(3 * n);
  for (size_t i = 0; i < n; ++i) {
    positions[3 * i] = data.paper[i].x, positions[3 * i + 1] = data.paper[i].y, positions[3 * i + 2] = data.paper[i].z;
  }
  ComputeVertexNormals(positions, data.indices, normals);
  engine::RenderMesh mesh;
  mesh.positions = positions;
  mesh.normals = normals;
  mesh.indices = data.indices;
  mesh.base_colour = {0.80f, 0.79f, 0.78f, 1.0f};

  // Views as wide as the hand needs at the requested height.
  const uint32_t h = std::clamp<uint32_t>(options.view_height, 200, 4096);
  const glm::vec3 extent = data.hi - data.lo;
  const double aspect = std::clamp((extent.x + 0.08 * extent.z) / std::max(1e-3f, 1.08f * extent.z), 0.35, 1.3);
  const uint32_t w = static_cast<uint32_t>(std::lround(h * aspect / 2.0) * 2);
  std::array<engine::Camera, 2> cameras;
  for (int v = 0; v < 2; ++v) {
    cameras[v] = engine::FrameBox(data.lo, data.hi, kViews[v].forward, glm::vec3(0, 0, 1), w, h,
                                  engine::Projection::Orthographic, 0.03f);
  }

  // The renderer: the GPU's when it can draw, else the CPU rasteriser.
  std::unique_ptr<engine::OffscreenRenderer> gpu;
  std::string renderer_name = "cpu rasteriser";
  if (ctx) {
    try {
      engine::OffscreenRendererDesc desc;
      desc.width = w;
      desc.height = h;
      gpu = std::make_unique<engine::OffscreenRenderer>(*ctx, desc);
      gpu->SetMesh(mesh);
      renderer_name = "Vulkan, " + ctx->info().name;
    } catch (const engine::VulkanError& e) {
      spdlog::warn("figures: drawing the mesh views on the CPU: {}", e.what());
      gpu.reset();
    }
  }
  std::vector<uint8_t> rgba(static_cast<size_t>(w) * h * 4);
  auto render = [&](int view, std::span<const engine::Marker> markers) {
    engine::RenderFrame frame;
    frame.camera = cameras[view];
    frame.markers = markers;
    frame.rgba = rgba;
    if (gpu) {
      gpu->Render(frame);
    } else {
      RasteriseCpu(mesh, frame, w, h);
    }
  };

  // Landmarks per figure.
  std::vector<Landmark> red;
  for (int f = 0; f < kFingerCount; ++f) {
    red.push_back({data.tips[f], std::string(kFingerNames[f]) + " tip", "tip", kTipRed, 6.5f});
  }
  for (const NamedRoot& r : UniqueRoots(data)) red.push_back({r.point, r.label + " root", "root", kTipRed, 5.0f});
  std::vector<Landmark> with_joints;
  auto is_tip_joint = [](int j) {
    for (int f = 0; f < kFingerCount; ++f) {
      if (j == FingerTipJoint(static_cast<Finger>(f))) return true;
    }
    return false;
  };
  for (int j = 0; j < kJointCount; ++j) {
    if (is_tip_joint(j)) continue;  // the red tips stand for them
    with_joints.push_back({data.joints[j], std::string(kJointNames[j]), "joint", kJointGreen, 5.0f});
  }
  with_joints.insert(with_joints.end(), red.begin(), red.end());

  const int margin = 34, gap = 40, top = 96;
  const int width = 2 * static_cast<int>(w) + 2 * margin + gap;
  const int height = top + static_cast<int>(h) + 96;
  std::vector<FigureFile> files;
  const std::filesystem::path paths[2] = {figure4, figure5};
  for (int fig = 0; fig < 2; ++fig) {
    const std::vector<Landmark>& landmarks = fig == 0 ? red : with_joints;
    std::vector<engine::Marker> markers;
    for (const Landmark& l : landmarks) {
      engine::Marker m;
      m.position = glm::vec3(l.point);
      m.colour = Vec4(l.colour);
      m.radius = l.radius;
      markers.push_back(m);
    }
    Canvas canvas(width, height);
    cairo_t* cr = canvas.cr();
    FigureFile file;
    file.name = fig == 0 ? "figure4" : "figure5";
    file.path = paths[fig];
    file.width = width;
    file.height = height;
    file.renderer = renderer_name;
    for (int v = 0; v < 2; ++v) {
      render(v, markers);
      const int ox = margin + v * (static_cast<int>(w) + gap), oy = top;
      canvas.Blit(rgba.data(), static_cast<int>(w), static_cast<int>(h), ox, oy);
      cairo_set_source_rgba(cr, 0, 0, 0, 0.25);
      cairo_set_line_width(cr, 1.0);
      cairo_rectangle(cr, ox - 0.5, oy - 0.5, w + 1.0, h + 1.0);
      cairo_stroke(cr);
      SetFont(cr, 15, true);
      cairo_set_source_rgb(cr, kInk.r, kInk.g, kInk.b);
      DrawText(cr, ox, oy - 10, kViews[v].title);
      for (const Landmark& l : landmarks) {
        const glm::vec3 p = engine::ProjectToPixel(cameras[v], glm::vec3(l.point), w, h);
        file.markers.push_back({l.label, l.kind, v, {ox + p.x, oy + p.y}, {l.point.x, l.point.z}, Rgb8(l.colour)});
        if (fig == 0 && l.kind == "tip") {
          SetFont(cr, 13);
          DrawHaloText(cr, ox + p.x, oy + p.y - 13, l.label.substr(0, l.label.find(' ')), kInk, Anchor::Centre);
        }
      }
      // Scale bar: 20 mm (orthographic views).
      const double bar = 20.0 * cameras[v].pixels_per_unit;
      const double by = oy + h + 26;
      cairo_set_source_rgb(cr, kInk.r, kInk.g, kInk.b);
      cairo_set_line_width(cr, 3.0);
      cairo_move_to(cr, ox, by);
      cairo_line_to(cr, ox + bar, by);
      cairo_stroke(cr);
      SetFont(cr, 12);
      DrawText(cr, ox + bar + 8, by + 4, "20 mm");
    }
    SetFont(cr, 19, true);
    cairo_set_source_rgb(cr, kInk.r, kInk.g, kInk.b);
    DrawText(cr, margin, 34, fig == 0 ? "Figure 4. Fingertips and finger roots on the scan"
                                      : "Figure 5. Joints, fingertips and finger roots on the scan");
    SetFont(cr, 13);
    const std::string hand = data.result->landmarks.hand == Handedness::Right ? "Right hand" : "Left hand";
    DrawText(cr, margin, 58, hand + ", " + Thousands(n) + " vertices, " + Thousands(data.indices.size() / 3) +
                                 " triangles; orthographic views, rendered by " + renderer_name + ".");
    std::vector<LegendEntry> legend = {{"fingertips and finger roots", kTipRed, LegendEntry::Marker}};
    if (fig == 1) legend.push_back({"joints (centres, drawn on top)", kJointGreen, LegendEntry::Marker});
    Plot legend_anchor(cr, 0, 0, 1, 1, 0, 1, 0, 1);
    legend_anchor.Legend(width - margin - 250, top + h + 14, legend, 12.5);
    WritePngAtomic(canvas.surface(), paths[fig]);
    files.push_back(std::move(file));
  }
  return files;
}

}  // namespace handrig::figures
