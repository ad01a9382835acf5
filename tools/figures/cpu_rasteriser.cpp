#include "tools/figures/cpu_rasteriser.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace handrig::figures {

namespace {

using glm::vec3;
using glm::vec4;

constexpr int kSuper = 2;  // samples per pixel along each axis

struct ShadedVertex {
  vec3 screen;     // supersampled pixel x, y and depth
  float inv_w;     // 1 / clip w, for perspective-correct attributes
  vec3 view_pos;   // view-space position
  vec3 view_normal;
  vec4 colour;
  bool visible;    // in front of the eye
};

// The mesh fragment shader (shaders/render_mesh.frag), on the CPU.
vec3 Shade(vec3 n, const vec3& view_pos, const vec4& colour, const engine::Lighting& l, const vec3& fill, bool perspective) {
  const vec3 to_eye = perspective ? glm::normalize(-view_pos) : vec3(0, 0, 1);
  n = glm::dot(n, n) > 0.0f ? glm::normalize(n) : to_eye;
  if (glm::dot(n, to_eye) < 0.0f) n = -n;
  const float head = std::max(glm::dot(n, to_eye), 0.0f);
  const float fill_light = std::max(glm::dot(n, fill), 0.0f);
  const float diffuse = l.ambient + l.headlight * head + l.fill * fill_light;
  const float highlight = l.specular * std::pow(head, std::max(l.shininess, 1.0f));
  return glm::min(vec3(colour) * diffuse + vec3(highlight), vec3(1.0f));
}

}  // namespace

void RasteriseCpu(const engine::RenderMesh& mesh, const engine::RenderFrame& frame, uint32_t width, uint32_t height) {
  mesh.Check();
  frame.Check(width, height);
  const engine::Camera& cam = frame.camera;
  const engine::Lighting& l = frame.lighting;
  const bool perspective = cam.kind == engine::Projection::Perspective;
  const vec3 fill = glm::length(l.fill_direction) > 0 ? glm::normalize(l.fill_direction) : vec3(0, 0, 1);
  const int sw = static_cast<int>(width) * kSuper, sh = static_cast<int>(height) * kSuper;
  const glm::mat3 normal_matrix(cam.view);

  const size_t n = mesh.positions.size() / 3;
  std::vector<ShadedVertex> verts(n);
  for (size_t i = 0; i < n; ++i) {
    ShadedVertex& v = verts[i];
    const vec4 vp = cam.view * vec4(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2], 1.0f);
    const vec4 clip = cam.projection * vp;
    v.view_pos = vec3(vp);
    v.visible = clip.w > 0.0f;
    v.inv_w = v.visible ? 1.0f / clip.w : 0.0f;
    v.screen = vec3((clip.x * v.inv_w + 1.0f) * 0.5f * sw, (clip.y * v.inv_w + 1.0f) * 0.5f * sh, clip.z * v.inv_w);
    v.view_normal = mesh.normals.empty()
                        ? vec3(0.0f)
                        : normal_matrix * vec3(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
    v.colour = mesh.colours.empty() ? glm::clamp(mesh.base_colour, vec4(0.0f), vec4(1.0f))
                                    : vec4(mesh.colours[4 * i], mesh.colours[4 * i + 1], mesh.colours[4 * i + 2],
                                           mesh.colours[4 * i + 3]) / 255.0f;
  }

  std::vector<vec4> colour(static_cast<size_t>(sw) * sh, glm::clamp(l.background, vec4(0.0f), vec4(1.0f)));
  std::vector<float> depth(static_cast<size_t>(sw) * sh, 1.0f);
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const ShadedVertex& a = verts[mesh.indices[t]];
    const ShadedVertex& b = verts[mesh.indices[t + 1]];
    const ShadedVertex& c = verts[mesh.indices[t + 2]];
    if (!a.visible || !b.visible || !c.visible) continue;
    const float area = (b.screen.x - a.screen.x) * (c.screen.y - a.screen.y) -
                       (c.screen.x - a.screen.x) * (b.screen.y - a.screen.y);
    if (!(std::abs(area) > 1e-12f)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.screen.x, b.screen.x, c.screen.x}))));
    const int x1 = std::min(sw - 1, static_cast<int>(std::ceil(std::max({a.screen.x, b.screen.x, c.screen.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.screen.y, b.screen.y, c.screen.y}))));
    const int y1 = std::min(sh - 1, static_cast<int>(std::ceil(std::max({a.screen.y, b.screen.y, c.screen.y}))));
    if (x0 > x1 || y0 > y1) continue;
    const vec3 face = glm::cross(b.view_pos - a.view_pos, c.view_pos - a.view_pos);
    const float inv_area = 1.0f / area;
    for (int y = y0; y <= y1; ++y) {
      const float py = y + 0.5f;
      for (int x = x0; x <= x1; ++x) {
        const float px = x + 0.5f;
        const float w0 = ((b.screen.x - px) * (c.screen.y - py) - (c.screen.x - px) * (b.screen.y - py)) * inv_area;
        const float w1 = ((c.screen.x - px) * (a.screen.y - py) - (a.screen.x - px) * (c.screen.y - py)) * inv_area;
        const float w2 = 1.0f - w0 - w1;
        if (w0 < 0.0f || w1 < 0.0f || w2 < 0.0f) continue;
        const float z = w0 * a.screen.z + w1 * b.screen.z + w2 * c.screen.z;
        const size_t k = static_cast<size_t>(y) * sw + x;
        if (z < 0.0f || z > 1.0f || z > depth[k]) continue;
        depth[k] = z;
        // Perspective-correct weights (equal to w0..w2 for orthographic cameras).
        float q0 = w0 * a.inv_w, q1 = w1 * b.inv_w, q2 = w2 * c.inv_w;
        const float qs = 1.0f / (q0 + q1 + q2);
        q0 *= qs, q1 *= qs, q2 *= qs;
        vec3 normal = q0 * a.view_normal + q1 * b.view_normal + q2 * c.view_normal;
        if (glm::dot(normal, normal) < 1e-24f) normal = face;
        const vec3 pos = q0 * a.view_pos + q1 * b.view_pos + q2 * c.view_pos;
        const vec4 albedo = q0 * a.colour + q1 * b.colour + q2 * c.colour;
        colour[k] = vec4(Shade(normal, pos, albedo, l, fill, perspective), albedo.a);
      }
    }
  }

  // Resolve the supersamples, then draw the markers at pixel resolution as the GPU does.
  std::vector<vec4> image(static_cast<size_t>(width) * height);
  for (uint32_t y = 0; y < height; ++y) {
    for (uint32_t x = 0; x < width; ++x) {
      vec4 sum(0.0f);
      for (int dy = 0; dy < kSuper; ++dy)
        for (int dx = 0; dx < kSuper; ++dx) sum += colour[static_cast<size_t>(y * kSuper + dy) * sw + x * kSuper + dx];
      image[static_cast<size_t>(y) * width + x] = sum / static_cast<float>(kSuper * kSuper);
    }
  }
  const float scale = std::abs(cam.projection[1][1]) * 0.5f * static_cast<float>(height);
  for (const engine::Marker& m : frame.markers) {
    const vec4 vp = cam.view * vec4(m.position, 1.0f);
    const vec4 clip = cam.projection * vp;
    if (!(clip.w > 0.0f)) continue;
    const float cx = (clip.x / clip.w + 1.0f) * 0.5f * width, cy = (clip.y / clip.w + 1.0f) * 0.5f * height;
    float r = m.radius;
    if (m.world_size) r *= perspective ? scale / std::max(-vp.z, 1e-6f) : scale;
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - r - 1))), x1 = std::min<int>(width - 1, static_cast<int>(std::ceil(cx + r + 1)));
    const int y0 = std::max(0, static_cast<int>(std::floor(cy - r - 1))), y1 = std::min<int>(height - 1, static_cast<int>(std::ceil(cy + r + 1)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const float ox = x + 0.5f - cx, oy = y + 0.5f - cy;
        const float d = std::sqrt(ox * ox + oy * oy);
        const float coverage = std::clamp(r + 0.5f - d, 0.0f, 1.0f);
        if (coverage <= 0.0f) continue;
        vec3 c(m.colour);
        if (m.world_size) {
          const float qx = ox / std::max(r, 1e-6f), qy = oy / std::max(r, 1e-6f);
          const float nz = std::sqrt(std::max(1.0f - qx * qx - qy * qy, 0.0f));
          const float head = nz, fl = std::max(glm::dot(vec3(qx, -qy, nz), fill), 0.0f);
          c = glm::min(c * (0.35f + 0.5f * head + 0.25f * fl) + vec3(0.25f * std::pow(head, 24.0f)), vec3(1.0f));
        }
        const float rim = std::clamp(d - (r - 1.25f) + 0.5f, 0.0f, 1.0f) * m.outline.a;
        c = glm::mix(c, vec3(m.outline), rim);
        const float alpha = m.colour.a * coverage;
        vec4& dst = image[static_cast<size_t>(y) * width + x];
        dst = vec4(c * alpha + vec3(dst) * (1.0f - alpha), alpha + dst.a * (1.0f - alpha));
      }
    }
  }
  for (size_t i = 0; i < image.size(); ++i) {
    for (int ch = 0; ch < 4; ++ch) {
      frame.rgba[4 * i + ch] = static_cast<uint8_t>(std::lround(std::clamp(image[i][ch], 0.0f, 1.0f) * 255.0f));
    }
  }
}

}  // namespace handrig::figures
