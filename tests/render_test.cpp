// engine/offscreen_renderer: known meshes rendered headless, checked pixel by pixel, under the
// validation layers (synchronization validation included).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/offscreen_renderer.h"
#include "tests/vulkan_test.h"

namespace handrig::engine {
namespace {

using test::VulkanTest;

struct TestMesh {
  std::vector<float> positions, normals;
  std::vector<uint8_t> colours;
  std::vector<uint32_t> indices;
  RenderMesh View() const {
    RenderMesh m;
    m.positions = positions;
    m.normals = normals;
    m.colours = colours;
    m.indices = indices;
    return m;
  }
};

// A UV sphere of `radius` about `centre`, with exact normals.
TestMesh Sphere(float radius, glm::vec3 centre = glm::vec3(0.0f), int rings = 48, int segments = 96) {
  TestMesh m;
  for (int r = 0; r <= rings; ++r) {
    const double th = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double ph = 2 * M_PI * s / segments;
      const glm::vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      const glm::vec3 p = centre + radius * n;
      m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
      m.normals.insert(m.normals.end(), {n.x, n.y, n.z});
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = r * segments + s, b = r * segments + (s + 1) % segments;
      const uint32_t c = a + segments, d = b + segments;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
  }
  return m;
}

// An axis-aligned square in the plane z = `z`, one colour, normal +z.
void AddSquare(TestMesh& m, float x0, float y0, float x1, float y1, float z, std::array<uint8_t, 4> rgba) {
  const uint32_t base = static_cast<uint32_t>(m.positions.size() / 3);
  const float xs[4] = {x0, x1, x1, x0}, ys[4] = {y0, y0, y1, y1};
  for (int i = 0; i < 4; ++i) {
    m.positions.insert(m.positions.end(), {xs[i], ys[i], z});
    m.normals.insert(m.normals.end(), {0.0f, 0.0f, 1.0f});
    m.colours.insert(m.colours.end(), rgba.begin(), rgba.end());
  }
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

struct Image {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;
  Image(uint32_t w, uint32_t h) : width(w), height(h), rgba(static_cast<size_t>(w) * h * 4) {}
  const uint8_t* At(int x, int y) const { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  const uint8_t* At(glm::vec3 p) const { return At(static_cast<int>(p.x), static_cast<int>(p.y)); }
  bool IsBackground(int x, int y) const {
    const uint8_t* p = At(x, y);
    return p[0] == 255 && p[1] == 255 && p[2] == 255;
  }
  size_t Covered() const {
    size_t n = 0;
    for (uint32_t y = 0; y < height; ++y)
      for (uint32_t x = 0; x < width; ++x) n += !IsBackground(x, y);
    return n;
  }
  glm::dvec2 CoveredCentroid() const {
    glm::dvec2 sum(0.0);
    size_t n = 0;
    for (uint32_t y = 0; y < height; ++y)
      for (uint32_t x = 0; x < width; ++x)
        if (!IsBackground(x, y)) sum += glm::dvec2(x + 0.5, y + 0.5), ++n;
    return n ? sum / static_cast<double>(n) : glm::dvec2(-1.0);
  }
};

Camera FrontCamera(const glm::vec3& lo, const glm::vec3& hi, const Image& img,
                   Projection kind = Projection::Orthographic) {
  return FrameBox(lo, hi, glm::vec3(0, 0, -1), glm::vec3(0, 1, 0), img.width, img.height, kind, 0.1f);
}

void Render(OffscreenRenderer& r, const Camera& cam, Image& img, std::span<const Marker> markers = {}) {
  RenderFrame f;
  f.camera = cam;
  f.markers = markers;
  f.rgba = img.rgba;
  r.Render(f);
}

using RenderTest = VulkanTest;

TEST_F(RenderTest, SphereCoversItsProjectedDiscAndTheBackgroundStaysClear) {
  OffscreenRendererDesc desc;
  desc.width = 320;
  desc.height = 240;  // not square: a wrong aspect would squash the disc
  OffscreenRenderer renderer(ctx(), desc);
  EXPECT_EQ(renderer.width(), 320u);
  EXPECT_EQ(renderer.height(), 240u);
  const TestMesh sphere = Sphere(1.0f);
  renderer.SetMesh(sphere.View());
  EXPECT_EQ(renderer.vertex_count(), sphere.positions.size() / 3);
  EXPECT_EQ(renderer.triangle_count(), sphere.indices.size() / 3);
  Image img(320, 240);
  const Camera cam = FrontCamera(glm::vec3(-1), glm::vec3(1), img);
  ASSERT_GT(cam.pixels_per_unit, 0.0f);
  Render(renderer, cam, img);

  // Exactly the clear colour far from the sphere; lit grey at its centre.
  EXPECT_TRUE(img.IsBackground(0, 0));
  EXPECT_TRUE(img.IsBackground(319, 239));
  EXPECT_TRUE(img.IsBackground(5, 120));
  const uint8_t* c = img.At(160, 120);
  EXPECT_FALSE(img.IsBackground(160, 120));
  EXPECT_NEAR(c[0], c[1], 2);
  EXPECT_NEAR(c[1], c[2], 2);
  EXPECT_GT(c[0], 170);  // headlight straight on: well above the ambient level (0.16 * 204)
  EXPECT_EQ(c[3], 255);

  // The covered area is the projected disc (r = pixels_per_unit), centred in the image.
  const double r = cam.pixels_per_unit;
  const double area = M_PI * r * r;
  EXPECT_NEAR(static_cast<double>(img.Covered()), area, 0.02 * area) << "radius " << r << " px";
  const glm::dvec2 centroid = img.CoveredCentroid();
  EXPECT_NEAR(centroid.x, 160.0, 0.5);
  EXPECT_NEAR(centroid.y, 120.0, 0.5);
  // Rim darker than the centre: the headlight falls off with the normal.
  const uint8_t* rim = img.At(static_cast<int>(160 + 0.97 * r), 120);
  EXPECT_FALSE(img.IsBackground(static_cast<int>(160 + 0.97 * r), 120));
  EXPECT_LT(rim[0] + 20, c[0]);
}

TEST_F(RenderTest, MarkersShowTheirColourWhereTheyProjectEvenInsideTheMesh) {
  OffscreenRendererDesc desc;
  desc.width = 256;
  desc.height = 256;
  OffscreenRenderer renderer(ctx(), desc);
  const TestMesh sphere = Sphere(1.0f);
  renderer.SetMesh(sphere.View());
  Image img(256, 256);
  const Camera cam = FrontCamera(glm::vec3(-1), glm::vec3(1), img);

  std::vector<Marker> markers(3);
  markers[0].position = glm::vec3(0.0f);  // the sphere's centre: hidden to a depth test
  markers[0].colour = glm::vec4(1, 0, 0, 1);
  markers[0].radius = 6.0f;
  markers[1].position = glm::vec3(0.5f, 0.5f, -0.9f);  // behind the front surface
  markers[1].colour = glm::vec4(0, 0, 1, 1);
  markers[1].radius = 5.0f;
  markers[2].position = glm::vec3(-1.1f, -1.1f, 0.0f);  // outside the sphere, on the background
  markers[2].colour = glm::vec4(0, 0.8f, 0, 1);
  markers[2].radius = 0.08f;
  markers[2].world_size = true;
  Render(renderer, cam, img, markers);

  const glm::vec3 p0 = ProjectToPixel(cam, markers[0].position, 256, 256);
  EXPECT_NEAR(p0.x, 128.0f, 0.01f);
  EXPECT_NEAR(p0.y, 128.0f, 0.01f);
  const uint8_t* a = img.At(p0);
  EXPECT_GE(a[0], 250);
  EXPECT_LE(a[1], 5);
  EXPECT_LE(a[2], 5);
  const glm::vec3 p1 = ProjectToPixel(cam, markers[1].position, 256, 256);
  EXPECT_GT(p1.x, 128.0f);  // +x is right
  EXPECT_LT(p1.y, 128.0f);  // +y is up, rows run down
  const uint8_t* b = img.At(p1);
  EXPECT_LE(b[0], 5);
  EXPECT_LE(b[1], 5);
  EXPECT_GE(b[2], 250);
  // Beside the disc (radius 5 px + rim) the sphere shows again.
  const uint8_t* beside = img.At(static_cast<int>(p1.x) + 9, static_cast<int>(p1.y));
  EXPECT_NEAR(beside[0], beside[2], 3);

  // World-size marker: a shaded sphere of 0.08 units radius.
  const glm::vec3 p2 = ProjectToPixel(cam, markers[2].position, 256, 256);
  const float r2 = 0.08f * cam.pixels_per_unit;
  ASSERT_GT(r2, 5.0f);
  const uint8_t* g = img.At(p2);
  EXPECT_GT(g[1], 150);
  EXPECT_LT(g[0], 90);
  EXPECT_FALSE(img.IsBackground(static_cast<int>(p2.x + r2 - 2.5f), static_cast<int>(p2.y)));
  EXPECT_TRUE(img.IsBackground(static_cast<int>(p2.x + r2 + 2.5f), static_cast<int>(p2.y)));
}

TEST_F(RenderTest, DepthTestKeepsTheNearerSurfaceWhateverTheDrawOrder) {
  OffscreenRendererDesc desc;
  desc.width = 128;
  desc.height = 128;
  OffscreenRenderer renderer(ctx(), desc);
  Image img(128, 128);
  const Camera cam = FrontCamera(glm::vec3(-1, -1, -1), glm::vec3(1, 1, 1), img);
  for (int near_first = 0; near_first < 2; ++near_first) {
    TestMesh m;
    if (near_first) AddSquare(m, -0.8f, -0.8f, 0.3f, 0.3f, 0.5f, {230, 20, 20, 255});
    AddSquare(m, -0.3f, -0.3f, 0.8f, 0.8f, -0.5f, {20, 230, 20, 255});
    if (!near_first) AddSquare(m, -0.8f, -0.8f, 0.3f, 0.3f, 0.5f, {230, 20, 20, 255});
    renderer.SetMesh(m.View());
    Render(renderer, cam, img);
    const uint8_t* overlap = img.At(ProjectToPixel(cam, glm::vec3(0.0f, 0.0f, 0.0f), 128, 128));
    EXPECT_GT(overlap[0], 150) << "near_first " << near_first;
    EXPECT_LT(overlap[1], 60) << "near_first " << near_first;
    const uint8_t* far_only = img.At(ProjectToPixel(cam, glm::vec3(0.6f, 0.6f, -0.5f), 128, 128));
    EXPECT_GT(far_only[1], 150);
    EXPECT_LT(far_only[0], 60);
  }
}

TEST_F(RenderTest, RepeatedRendersAreIdenticalAndFollowVertexUpdates) {
  OffscreenRendererDesc desc;
  desc.width = 200;
  desc.height = 160;
  OffscreenRenderer renderer(ctx(), desc);
  TestMesh sphere = Sphere(0.5f, glm::vec3(0.0f), 24, 48);
  renderer.SetMesh(sphere.View());
  Image first(200, 160), again(200, 160);
  const Camera cam = FrontCamera(glm::vec3(-2, -1, -1), glm::vec3(2, 1, 1), first);
  Render(renderer, cam, first);
  Render(renderer, cam, again);
  EXPECT_EQ(first.rgba, again.rgba);

  // Animation: move the vertices frame by frame; the disc follows.
  const glm::dvec2 c0 = first.CoveredCentroid();
  std::vector<float> moved = sphere.positions;
  for (int frame = 1; frame <= 12; ++frame) {
    const float dx = 0.1f * frame;
    for (size_t i = 0; i < moved.size(); i += 3) moved[i] = sphere.positions[i] + dx;
    renderer.UpdateVertices(moved, sphere.normals);
    Render(renderer, cam, again);
    const glm::dvec2 c = again.CoveredCentroid();
    EXPECT_NEAR(c.x - c0.x, dx * cam.pixels_per_unit, 0.5) << "frame " << frame;
    EXPECT_NEAR(c.y, c0.y, 0.5) << "frame " << frame;
  }
  // Back where it started: the first image again.
  renderer.UpdateVertices(sphere.positions, sphere.normals);
  Render(renderer, cam, again);
  EXPECT_EQ(first.rgba, again.rgba);
}

TEST_F(RenderTest, StagedUploadsDrawTheSameImage) {
  OffscreenRendererDesc desc;
  desc.width = 160;
  desc.height = 160;
  OffscreenRenderer direct(ctx(), desc);
  desc.force_staging = true;
  OffscreenRenderer staged(ctx(), desc);
  TestMesh sphere = Sphere(1.0f, glm::vec3(0.0f), 24, 48);
  Image a(160, 160), b(160, 160);
  const Camera cam = FrontCamera(glm::vec3(-1), glm::vec3(1), a);
  direct.SetMesh(sphere.View());
  staged.SetMesh(sphere.View());
  Render(direct, cam, a);
  Render(staged, cam, b);
  EXPECT_GT(a.Covered(), 1000u);
  EXPECT_EQ(a.rgba, b.rgba);
  // Updates go through staging too.
  for (size_t i = 1; i < sphere.positions.size(); i += 3) sphere.positions[i] += 0.25f;
  direct.UpdateVertices(sphere.positions, sphere.normals);
  staged.UpdateVertices(sphere.positions, sphere.normals);
  Render(direct, cam, a);
  Render(staged, cam, b);
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_LT(a.CoveredCentroid().y, 80.0 - 0.2 * cam.pixels_per_unit);  // moved up on screen
}

TEST_F(RenderTest, PerspectiveCornersLandWhereProjectToPixelSays) {
  OffscreenRendererDesc desc;
  desc.width = 240;
  desc.height = 180;
  OffscreenRenderer renderer(ctx(), desc);
  // A box seen face on in perspective: the near corners spread wider than the far ones.
  TestMesh m;
  AddSquare(m, -1, -1, 1, 1, 1, {200, 200, 200, 255});
  AddSquare(m, -1, -1, 1, 1, -1, {200, 200, 200, 255});
  renderer.SetMesh(m.View());
  Image img(240, 180);
  const Camera cam = FrameBox(glm::vec3(-1), glm::vec3(1), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0), 240, 180,
                              Projection::Perspective, 0.05f, 0.8f);
  std::vector<Marker> markers;
  for (int c = 0; c < 8; ++c) {
    Marker mk;
    mk.position = glm::vec3((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
    mk.colour = glm::vec4(0.1f, 0.2f, 0.95f, 1);
    mk.radius = 3.5f;
    markers.push_back(mk);
  }
  Render(renderer, cam, img, markers);
  for (const Marker& mk : markers) {
    const glm::vec3 p = ProjectToPixel(cam, mk.position, 240, 180);
    ASSERT_TRUE(p.x >= 0 && p.x < 240 && p.y >= 0 && p.y < 180) << "corner off screen";
    EXPECT_GE(p.z, 0.0f);
    EXPECT_LE(p.z, 1.0f);
    const uint8_t* px = img.At(p);
    EXPECT_GE(px[2], 235);
    EXPECT_LE(px[0], 35);
  }
  const float near_w = ProjectToPixel(cam, glm::vec3(1, 0, 1), 240, 180).x - ProjectToPixel(cam, glm::vec3(-1, 0, 1), 240, 180).x;
  const float far_w = ProjectToPixel(cam, glm::vec3(1, 0, -1), 240, 180).x - ProjectToPixel(cam, glm::vec3(-1, 0, -1), 240, 180).x;
  EXPECT_GT(near_w, 1.2f * far_w);
  // The near square covers its projected extent: its centre is drawn, a point just outside it is not.
  EXPECT_FALSE(img.IsBackground(120, 90));
  const glm::vec3 outside = ProjectToPixel(cam, glm::vec3(1.08f, 0, 1), 240, 180);
  EXPECT_TRUE(img.IsBackground(static_cast<int>(outside.x), static_cast<int>(outside.y)));
}

TEST_F(RenderTest, BackFacesAreLitLikeFrontFacesAndMissingNormalsShadeFlat) {
  OffscreenRendererDesc desc;
  desc.width = 96;
  desc.height = 96;
  OffscreenRenderer renderer(ctx(), desc);
  Image front(96, 96), back(96, 96), flat(96, 96);
  const Camera cam = FrontCamera(glm::vec3(-1), glm::vec3(1), front);
  TestMesh m;
  AddSquare(m, -0.5f, -0.5f, 0.5f, 0.5f, 0.0f, {200, 200, 200, 255});
  renderer.SetMesh(m.View());
  Render(renderer, cam, front);
  for (size_t i = 2; i < m.normals.size(); i += 3) m.normals[i] = -1.0f;  // facing away from the eye
  renderer.SetMesh(m.View());
  Render(renderer, cam, back);
  m.normals.clear();
  renderer.SetMesh(m.View());
  Render(renderer, cam, flat);
  const uint8_t* f = front.At(48, 48);
  EXPECT_GT(f[0], 150);
  EXPECT_EQ(f[0], back.At(48, 48)[0]);
  EXPECT_NEAR(f[0], flat.At(48, 48)[0], 2);
}

TEST_F(RenderTest, MultisamplingSmoothsEdges) {
  OffscreenRendererDesc desc;
  desc.width = 128;
  desc.height = 128;
  OffscreenRenderer renderer(ctx(), desc);
  if (renderer.samples() == 1) GTEST_SKIP() << "the device offers no multisampled colour+depth attachments";
  EXPECT_GE(renderer.samples(), 2u);
  TestMesh m;
  // A slanted dark triangle: its edge crosses pixels partially.
  m.positions = {-0.9f, -0.9f, 0.0f, 0.9f, -0.6f, 0.0f, -0.7f, 0.9f, 0.0f};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.colours = {0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0, 255};
  m.indices = {0, 1, 2};
  renderer.SetMesh(m.View());
  Image img(128, 128);
  Render(renderer, FrontCamera(glm::vec3(-1), glm::vec3(1), img), img);
  size_t partial = 0;
  for (size_t i = 0; i < img.rgba.size(); i += 4) partial += img.rgba[i] > 40 && img.rgba[i] < 215;
  EXPECT_GT(partial, 60u);  // the two slanted edges are ~2 x 130 px long
}

TEST_F(RenderTest, MarkersAloneOnAnEmptyMesh) {
  OffscreenRendererDesc desc;
  desc.width = 64;
  desc.height = 64;
  OffscreenRenderer renderer(ctx(), desc);
  Image img(64, 64);
  const Camera cam = FrontCamera(glm::vec3(-1), glm::vec3(1), img);
  Render(renderer, cam, img);
  EXPECT_EQ(img.Covered(), 0u);
  std::vector<Marker> markers(200);  // more than the initial marker buffer holds
  for (size_t i = 0; i < markers.size(); ++i) {
    markers[i].position = glm::vec3(-0.8f + 1.6f * static_cast<float>(i) / 199.0f, 0.0f, 0.0f);
    markers[i].radius = 2.0f;
    markers[i].outline.a = 0.0f;
  }
  Render(renderer, cam, img, markers);
  const glm::vec3 mid = ProjectToPixel(cam, glm::vec3(0.0f), 64, 64);
  const uint8_t* p = img.At(mid);
  EXPECT_GE(p[0], 250);
  EXPECT_LE(p[1], 5);
  EXPECT_TRUE(img.IsBackground(32, 5));
}

// Validate() names what is wrong without a device; SetMesh and Render throw it.
TEST(RenderInput, ValidateNamesTheMalformedArray) {
  TestMesh m;
  AddSquare(m, 0, 0, 1, 1, 0, {1, 2, 3, 255});
  EXPECT_TRUE(m.View().Validate()) << m.View().Validate().why;
  m.colours.pop_back();
  EXPECT_EQ(m.View().Validate().why, "15 colour bytes for 4 vertices (RGBA8: 4 per vertex)");
  m.colours.push_back(255);
  m.positions[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(m.View().Validate().why, "vertex 1 has a non-finite coordinate");
  std::vector<uint8_t> small(32 * 31 * 4);
  RenderFrame f;
  f.rgba = small;
  EXPECT_EQ(f.Validate(32, 32).why, "the output holds 3968 bytes, the 32 x 32 RGBA8 image needs 4096");
  EXPECT_TRUE(f.Validate(32, 31));
}

TEST_F(RenderTest, BadInputIsRejectedWithAMessage) {
  OffscreenRendererDesc desc;
  desc.width = 32;
  desc.height = 32;
  OffscreenRenderer renderer(ctx(), desc);
  TestMesh m;
  AddSquare(m, 0, 0, 1, 1, 0, {1, 2, 3, 255});
  m.indices[4] = 17;
  try {
    renderer.SetMesh(m.View());
    FAIL() << "an index out of range was accepted";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 17 of 4"), std::string::npos) << e.what();
  }
  m.indices[4] = 2;
  m.colours.pop_back();
  EXPECT_THROW(renderer.SetMesh(m.View()), RenderError);
  m.colours.push_back(255);
  renderer.SetMesh(m.View());
  EXPECT_THROW(renderer.UpdateVertices(std::span<const float>(m.positions).first(9), {}), RenderError);
  std::vector<uint8_t> small(32 * 31 * 4);
  RenderFrame f;
  f.rgba = small;
  EXPECT_THROW(renderer.Render(f), RenderError);
  desc.width = 0;
  EXPECT_THROW(OffscreenRenderer(ctx(), desc), RenderError);
}

}  // namespace
}  // namespace handrig::engine
