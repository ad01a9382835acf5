// tools/figures: the paper's figures from a synthetic hand found by the landmark finder: valid
// PNGs of the reported size, not blank, markers of the right colour where the landmarks project,
// the CPU rasteriser against the GPU renderer, and bad input.
#include <gtest/gtest.h>

#include <cairo.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "compute/frame.h"
#include "compute/hand_norm.h"
#include "compute/landmark_finder.h"
#include "tests/vulkan_test.h"
#include "tools/figures/cpu_rasteriser.h"
#include "tools/figures/figures.h"
#include "tools/synth/generate.h"
#include "core/vertex_normals.h"

namespace handrig::figures {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Helpers

struct Scan {
  io::Mesh mesh;
  LandmarkResult result;
};

Scan MakeScan(Handedness hand = Handedness::Right, Units units = Units::Millimetres, bool random_pose = false) {
  synth::HandParams p;
  p.target_vertices = 80'000;
  p.hand = hand;
  p.units = units;
  if (random_pose) {
    p.orientation = synth::OrientationMode::Random;
    p.seed = 3;
  }
  Scan scan;
  scan.mesh = synth::GenerateHand(p).mesh;
  LandmarkFinder finder(nullptr);
  scan.result = finder.Find(scan.mesh.positions, scan.mesh.indices, LandmarkOptions{});
  return scan;
}

const Scan& RightHand() {
  static const Scan scan = MakeScan();
  return scan;
}

// A fresh folder per test (ctest runs the tests of this binary as parallel processes).
fs::path TestDir() {
#ifdef HANDRIG_TEST_DATA_DIR
  const char* base = HANDRIG_TEST_DATA_DIR;
#else
  const char* base = std::getenv("HANDRIG_TEST_DATA");
#endif
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(base && *base ? base : fs::temp_directory_path().string()) / "figures_test" /
                       (std::string(info->name()) + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

FigureOptions SmallOptions() {
  FigureOptions o;
  o.view_height = 520;  // keeps the CPU rasteriser quick
  return o;
}

// A decoded PNG.
class Png {
 public:
  explicit Png(const fs::path& path) {
    surface_ = cairo_image_surface_create_from_png(path.c_str());
    ok_ = cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS;
    if (ok_) {
      width_ = cairo_image_surface_get_width(surface_);
      height_ = cairo_image_surface_get_height(surface_);
      stride_ = cairo_image_surface_get_stride(surface_);
      data_ = cairo_image_surface_get_data(surface_);
    }
  }
  ~Png() { cairo_surface_destroy(surface_); }
  bool ok() const { return ok_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::array<int, 3> At(int x, int y) const {
    const unsigned char* p = data_ + static_cast<size_t>(y) * stride_ + 4 * x;  // B G R A
    return {p[2], p[1], p[0]};
  }
  bool White(int x, int y) const {
    const auto c = At(x, y);
    return c[0] >= 250 && c[1] >= 250 && c[2] >= 250;
  }
  // Whether a pixel within `radius` of (x, y) has the colour (each channel within tol).
  bool HasColourNear(glm::dvec2 p, std::array<uint8_t, 3> rgb, int radius = 4, int tol = 30) const {
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) {
        const int x = static_cast<int>(std::floor(p.x)) + dx, y = static_cast<int>(std::floor(p.y)) + dy;
        if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;
        const auto c = At(x, y);
        if (std::abs(c[0] - rgb[0]) <= tol && std::abs(c[1] - rgb[1]) <= tol && std::abs(c[2] - rgb[2]) <= tol) return true;
      }
    }
    return false;
  }
  double NonWhiteFraction() const {
    size_t n = 0;
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) n += !White(x, y);
    return static_cast<double>(n) / (static_cast<double>(width_) * height_);
  }
  size_t DistinctColours() const {
    std::map<int, int> seen;
    for (int y = 0; y < height_; y += 2)
      for (int x = 0; x < width_; x += 2) {
        const auto c = At(x, y);
        seen[(c[0] << 16) | (c[1] << 8) | c[2]]++;
      }
    return seen.size();
  }

 private:
  cairo_surface_t* surface_ = nullptr;
  bool ok_ = false;
  int width_ = 0, height_ = 0, stride_ = 0;
  unsigned char* data_ = nullptr;
};

bool HasPngSignature(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

// Least-squares line v = a + b u; returns the largest residual.
double FitLine(const std::vector<double>& u, const std::vector<double>& v, double* a, double* b) {
  const double n = static_cast<double>(u.size());
  double su = 0, sv = 0, suu = 0, suv = 0;
  for (size_t i = 0; i < u.size(); ++i) su += u[i], sv += v[i], suu += u[i] * u[i], suv += u[i] * v[i];
  *b = (n * suv - su * sv) / (n * suu - su * su);
  *a = (sv - *b * su) / n;
  double worst = 0;
  for (size_t i = 0; i < u.size(); ++i) worst = std::max(worst, std::abs(*a + *b * u[i] - v[i]));
  return worst;
}

const FigureFile& Find(const std::vector<FigureFile>& files, const std::string& name) {
  for (const auto& f : files) {
    if (f.name == name) return f;
  }
  throw std::runtime_error("no " + name);
}

const DrawnMarker& FindMarker(const FigureFile& file, const std::string& label, int panel = 0) {
  for (const auto& m : file.markers) {
    if (m.label == label && m.panel == panel) return m;
  }
  throw std::runtime_error(file.name + ": no marker " + label);
}

glm::dvec3 Paper(const LandmarkResult& r, const glm::dvec3& p) { return Apply(r.diagnostics.to_frame, p); }

// ---------------------------------------------------------------------------------------------
// Files

TEST(Figures, WritesFourCompleteNonBlankPngsOfTheReportedSize) {
  const Scan& scan = RightHand();
  const fs::path dir = TestDir() / "new" / "folder";  // created on demand
  const auto files = WriteFigures(dir, scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, SmallOptions());
  ASSERT_EQ(files.size(), 4u);
  const std::vector<std::string> names = {"figure1", "figure2", "figure4", "figure5"};
  for (size_t i = 0; i < files.size(); ++i) {
    const FigureFile& f = files[i];
    EXPECT_EQ(f.name, names[i]);
    ASSERT_TRUE(fs::is_regular_file(f.path)) << f.path;
    EXPECT_EQ(f.path.parent_path(), dir);
    EXPECT_TRUE(HasPngSignature(f.path)) << f.path;
    const Png png(f.path);
    ASSERT_TRUE(png.ok()) << f.path;
    EXPECT_EQ(png.width(), f.width);
    EXPECT_EQ(png.height(), f.height);
    EXPECT_GE(f.width, 500);
    EXPECT_GE(f.height, 520);  // mesh views: at least the view height asked for
    // Drawn, but not a black or grey wall either.
    const double ink = png.NonWhiteFraction();
    EXPECT_GT(ink, 0.05) << f.name;
    EXPECT_LT(ink, 0.85) << f.name;
    EXPECT_GT(png.DistinctColours(), 40u) << f.name;
    EXPECT_FALSE(f.markers.empty()) << f.name;
  }
  EXPECT_EQ(files[0].width, 1400);
  EXPECT_EQ(files[0].height, 860);
  EXPECT_EQ(files[2].renderer, "cpu rasteriser");
  // Only the four PNGs: no temp files left behind.
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().extension(), ".png") << e.path();
  }
  EXPECT_EQ(entries, 4u);
  // Writing again replaces the files in place.
  const auto again = WriteFigures(dir, scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, SmallOptions());
  EXPECT_EQ(again.size(), 4u);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 4);
}

// ---------------------------------------------------------------------------------------------
// Figure 1

TEST(Figures, HandBoundaryMarkersSitWhereTheirKeyAndHandNormPlot) {
  const Scan& scan = RightHand();
  FigureOptions o = SmallOptions();
  o.mesh_views = false;
  const auto files = WriteFigures(TestDir(), scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, o);
  ASSERT_EQ(files.size(), 2u);
  const FigureFile& fig = Find(files, "figure1");
  const Png png(fig.path);
  ASSERT_TRUE(png.ok());
  const LandmarkDiagnostics& d = scan.result.diagnostics;
  ASSERT_EQ(d.key, EnvelopeKey::Angle);  // default mode

  size_t tips = 0, roots = 0;
  std::vector<double> keys, norms, px, py;
  for (const DrawnMarker& m : fig.markers) {
    EXPECT_TRUE(png.HasColourNear(m.pixel, m.rgb, 2)) << m.label << " at " << m.pixel.x << "," << m.pixel.y;
    tips += m.kind == "tip";
    roots += m.kind == "root";
    keys.push_back(m.data.x), norms.push_back(m.data.y), px.push_back(m.pixel.x), py.push_back(m.pixel.y);
  }
  EXPECT_EQ(tips, 5u);
  EXPECT_EQ(roots, 6u);  // four webs shared by neighbours, two outer roots
  // Each tip's data is its landmark's polar angle (degrees) and Hand norm, computed here anew.
  for (int f = 0; f < kFingerCount; ++f) {
    const glm::dvec3 q = Paper(scan.result, scan.result.landmarks.fingers[f].tip);
    const DrawnMarker& m = FindMarker(fig, std::string(kFingerNames[f]) + " tip");
    EXPECT_NEAR(m.data.x, std::atan2(q.x - d.origin.x, q.z - d.origin.z) * 180.0 / M_PI, 1e-6);
    EXPECT_NEAR(m.data.y, glm::length(q - d.origin), 1e-6);
    EXPECT_EQ(m.rgb[0] > 150 && m.rgb[1] < 80 && m.rgb[2] < 80, true) << "tips are red";
  }
  // One linear map from data to pixels for every marker: x grows right, the Hand norm up.
  double a, b;
  EXPECT_LT(FitLine(keys, px, &a, &b), 0.5);
  EXPECT_GT(b, 0.0);
  EXPECT_LT(FitLine(norms, py, &a, &b), 0.5);
  EXPECT_LT(b, 0.0);
  // The middle fingertip is the highest point of the plot's landmarks.
  const double middle_y = FindMarker(fig, "middle tip").pixel.y;
  for (const DrawnMarker& m : fig.markers) EXPECT_LE(middle_y, m.pixel.y + 1e-9) << m.label;
  // Nothing above a tip: the Hand boundary is the upper envelope of every vertex drawn.
  for (int f = 1; f < kFingerCount; ++f) {
    const DrawnMarker& m = FindMarker(fig, std::string(kFingerNames[f]) + " tip");
    for (int y = 92; y < static_cast<int>(m.pixel.y) - 30; ++y) {
      const auto c = png.At(static_cast<int>(m.pixel.x), y);
      const bool grey_dot = std::abs(c[0] - 179) < 40 && std::abs(c[0] - c[2]) < 8 && c[0] < 235;
      if (y < m.pixel.y - 30 && grey_dot) {
        // Labels are red; grid lines are near-white: a mid-grey pixel here would be a vertex.
        ADD_FAILURE() << kFingerNames[f] << ": a vertex drawn above the tip at y " << y;
        break;
      }
    }
  }
}

TEST(Figures, PaperModeHandBoundaryPlotsX) {
  // The paper-mode finder needs spread fingers the synthetic default hand lacks; the x-keyed
  // Hand boundary of this scan, from the Hand-norm job itself, stands in for its diagnostics.
  Scan scan = RightHand();
  LandmarkDiagnostics& d = scan.result.diagnostics;
  d.key = EnvelopeKey::X;
  d.key_min = -150.0f;
  d.key_max = 150.0f;
  d.envelope.assign(kMaxEnvelopeBins, 0.0f);
  d.envelope_vertex.assign(kMaxEnvelopeBins, 0u);
  HandNormJob job;
  job.positions = scan.mesh.positions;
  job.to_frame = glm::mat4(d.to_frame);
  job.origin = glm::vec3(d.origin);
  job.key = EnvelopeKey::X;
  job.key_min = d.key_min;
  job.key_max = d.key_max;
  job.bins = kMaxEnvelopeBins;
  job.envelope = d.envelope;
  job.envelope_vertex = d.envelope_vertex;
  ASSERT_TRUE(job.Validate());
  job.Run(1);
  FigureOptions o = SmallOptions();
  o.mesh_views = false;
  const auto files = WriteFigures(TestDir(), scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, o);
  const FigureFile& fig = Find(files, "figure1");
  const Png png(fig.path);
  ASSERT_TRUE(png.ok());
  std::vector<double> xs, px;
  for (int f = 0; f < kFingerCount; ++f) {
    const glm::dvec3 q = Paper(scan.result, scan.result.landmarks.fingers[f].tip);
    const DrawnMarker& m = FindMarker(fig, std::string(kFingerNames[f]) + " tip");
    EXPECT_NEAR(m.data.x, q.x, 1e-6);  // x in mm, not an angle
    EXPECT_TRUE(png.HasColourNear(m.pixel, m.rgb, 2)) << m.label;
    xs.push_back(q.x), px.push_back(m.pixel.x);
  }
  double a, b;
  EXPECT_LT(FitLine(xs, px, &a, &b), 0.5);
  EXPECT_GT(b, 0.0);
  // A right hand's thumb lies at +x in the paper frame: rightmost in the plot.
  EXPECT_GT(FindMarker(fig, "thumb tip").pixel.x, FindMarker(fig, "little tip").pixel.x);
}

// ---------------------------------------------------------------------------------------------
// Figure 2

TEST(Figures, FingerBoundaryJointsLieInsideTheSilhouettesAtOneScale) {
  const Scan& scan = RightHand();
  FigureOptions o = SmallOptions();
  o.mesh_views = false;
  const auto files = WriteFigures(TestDir(), scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, o);
  const FigureFile& fig = Find(files, "figure2");
  const Png png(fig.path);
  ASSERT_TRUE(png.ok());
  const LandmarkDiagnostics& d = scan.result.diagnostics;
  std::vector<double> scales, origins;
  for (int f = 0; f < kFingerCount; ++f) {
    const FingerProfile& fp = d.fingers[f];
    const ProfileAxis& ax = fp.axis;
    std::vector<double> s, t, px, py;
    int joints = 0;
    for (const DrawnMarker& m : fig.markers) {
      if (m.panel != f) continue;
      EXPECT_TRUE(png.HasColourNear(m.pixel, m.rgb, 5)) << kFingerNames[f] << " " << m.label;
      s.push_back(m.data.x), t.push_back(m.data.y), px.push_back(m.pixel.x), py.push_back(m.pixel.y);
      if (m.kind != "joint") continue;
      ++joints;
      // The joint's (s, t) is its centre projected on the finger's plane, computed here anew...
      const std::optional<int> j = JointByName(m.label);
      ASSERT_TRUE(j.has_value()) << m.label;
      EXPECT_EQ(JointFinger(*j), static_cast<Finger>(f)) << m.label;
      const glm::dvec3 v = Paper(scan.result, scan.result.landmarks.joints[*j]) - glm::dvec3(ax.origin);
      EXPECT_NEAR(m.data.x, glm::dot(v, glm::dvec3(ax.axis)), 1e-6);
      EXPECT_NEAR(m.data.y, glm::dot(v, glm::dvec3(ax.t_dir)), 1e-6);
      // ...and lies between the palmar and dorsal silhouettes of its bin: inside the finger.
      const double ds = (ax.s_max - ax.s_min) / fp.bins;
      const int bin = std::clamp(static_cast<int>((m.data.x - ax.s_min) / ds), 0, static_cast<int>(fp.bins) - 1);
      ASSERT_GT(fp.count[bin], 0u) << m.label;
      EXPECT_GE(m.data.y, fp.t_min[bin] - 0.5) << m.label;
      EXPECT_LE(m.data.y, fp.t_max[bin] + 0.5) << m.label;
    }
    EXPECT_EQ(joints, 3) << kFingerNames[f];
    double a, b, c, e;
    EXPECT_LT(FitLine(s, px, &a, &b), 0.5) << kFingerNames[f];
    EXPECT_LT(FitLine(t, py, &c, &e), 0.5) << kFingerNames[f];
    EXPECT_NEAR(b, -e, 1e-6 * b) << "one data unit as long on both axes";
    scales.push_back(b);
    origins.push_back(a);
  }
  for (int f = 1; f < kFingerCount; ++f) {
    EXPECT_NEAR(scales[f], scales[0], 1e-6 * scales[0]) << "all fingers at one scale";
    EXPECT_NEAR(origins[f], origins[0], 0.5) << "s = 0 (the roots' midpoint) aligned in every panel";
  }
  // The thumb panel comes first, the little finger's last.
  EXPECT_LT(FindMarker(fig, "thumb tip", 0).pixel.y, FindMarker(fig, "little tip", 4).pixel.y);
}

// ---------------------------------------------------------------------------------------------
// Figures 4 and 5

// Checks one mesh-view figure: marker colours, an orthographic map from paper (x, z) to pixels
// per view, and the tips on the silhouette (mesh below them, background above).
void CheckMeshViews(const FigureFile& fig, const Scan& scan, bool labels_above_tips) {
  const Png png(fig.path);
  ASSERT_TRUE(png.ok());
  const bool right = scan.result.landmarks.hand == Handedness::Right;
  for (int view = 0; view < 2; ++view) {
    std::vector<double> x, z, px, py;
    std::vector<const DrawnMarker*> in_view;
    for (const DrawnMarker& m : fig.markers) {
      if (m.panel == view) in_view.push_back(&m);
    }
    for (size_t i = 0; i < in_view.size(); ++i) {
      const DrawnMarker& m = *in_view[i];
      x.push_back(m.data.x), z.push_back(m.data.y), px.push_back(m.pixel.x), py.push_back(m.pixel.y);
      // Markers are drawn in order: one that a later marker covers is not checked for colour.
      const bool covered = std::any_of(in_view.begin() + i + 1, in_view.end(), [&](const DrawnMarker* q) {
        return glm::length(q->pixel - m.pixel) < 13.0;
      });
      if (!covered) {
        EXPECT_TRUE(png.HasColourNear(m.pixel, m.rgb, 2, 35)) << fig.name << " view " << view << " " << m.label;
      }
    }
    ASSERT_GE(x.size(), 11u);
    double a, b, c, d;
    // Joints hidden behind others still count: markers are drawn on top, the map is exact.
    EXPECT_LT(FitLine(x, px, &a, &b), 0.75) << fig.name << " view " << view;
    EXPECT_LT(FitLine(z, py, &c, &d), 0.75) << fig.name << " view " << view;
    EXPECT_LT(d, 0.0) << "fingers point up";
    EXPECT_NEAR(std::abs(b), -d, 1e-3 * std::abs(d)) << "orthographic: one scale";
    // Palmar view: paper +x to the right; dorsal: mirrored. A right hand's thumb is at +x.
    EXPECT_EQ(b > 0, view == 0);
    const double thumb = FindMarker(fig, "thumb tip", view).pixel.x, little = FindMarker(fig, "little tip", view).pixel.x;
    EXPECT_EQ(thumb > little, (view == 0) == right) << fig.name << " view " << view;
    for (int f = 1; f < kFingerCount; ++f) {
      const glm::dvec2 p = FindMarker(fig, std::string(kFingerNames[f]) + " tip", view).pixel;
      EXPECT_FALSE(png.White(static_cast<int>(p.x), static_cast<int>(p.y + 16))) << "mesh below the " << kFingerNames[f] << " tip";
      if (!labels_above_tips) {
        EXPECT_TRUE(png.White(static_cast<int>(p.x), static_cast<int>(p.y - 16))) << "background beyond the " << kFingerNames[f] << " tip";
      }
    }
  }
}

TEST(Figures, MeshViewsShowTheLandmarksOnTheScanWithoutAVulkanDevice) {
  const Scan& scan = RightHand();
  const auto files = WriteFigures(TestDir(), scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, SmallOptions());
  const FigureFile& fig4 = Find(files, "figure4");
  const FigureFile& fig5 = Find(files, "figure5");
  EXPECT_EQ(fig4.renderer, "cpu rasteriser");
  size_t joints4 = 0, joints5 = 0;
  for (const auto& m : fig4.markers) joints4 += m.kind == "joint";
  for (const auto& m : fig5.markers) joints5 += m.kind == "joint";
  EXPECT_EQ(joints4, 0u);
  EXPECT_EQ(joints5, 2u * 20u);  // wrist + 19 finger joints (tips are drawn as tips), two views
  EXPECT_EQ(fig4.markers.size(), 2u * 11u);
  CheckMeshViews(fig4, scan, true);
  CheckMeshViews(fig5, scan, false);
}

TEST(Figures, LeftHandInCentimetresInAnyPose) {
  const Scan scan = MakeScan(Handedness::Left, Units::Centimetres, true);
  ASSERT_EQ(scan.result.landmarks.hand, Handedness::Left);
  const auto files = WriteFigures(TestDir(), scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, SmallOptions());
  const FigureFile& fig5 = Find(files, "figure5");
  CheckMeshViews(fig5, scan, false);
  // Marker data are paper-frame millimetres: the hand is about 185 mm long whatever the file's units.
  const double tip_z = FindMarker(fig5, "middle tip").data.y, wrist_z = FindMarker(fig5, "wrist").data.y;
  EXPECT_GT(tip_z - wrist_z, 150.0);
  EXPECT_LT(tip_z - wrist_z, 220.0);
}

using FiguresOnVulkan = test::VulkanTest;

TEST_F(FiguresOnVulkan, GpuAndCpuMeshViewsAgree) {
  const Scan& scan = RightHand();
  const fs::path dir = TestDir();
  const auto gpu = WriteFigures(dir / "gpu", scan.mesh.positions, scan.mesh.indices, scan.result, &ctx(), SmallOptions());
  const auto cpu = WriteFigures(dir / "cpu", scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, SmallOptions());
  const FigureFile& g = Find(gpu, "figure5");
  const FigureFile& c = Find(cpu, "figure5");
  EXPECT_EQ(g.renderer, "Vulkan, " + ctx().info().name);
  EXPECT_EQ(c.renderer, "cpu rasteriser");
  CheckMeshViews(g, scan, false);
  ASSERT_EQ(g.width, c.width);
  ASSERT_EQ(g.height, c.height);
  const Png a(g.path), b(c.path);
  size_t both = 0, either = 0;
  double diff = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      const bool ia = !a.White(x, y), ib = !b.White(x, y);
      both += ia && ib;
      either += ia || ib;
      const auto pa = a.At(x, y), pb = b.At(x, y);
      diff += std::abs(pa[0] - pb[0]) + std::abs(pa[1] - pb[1]) + std::abs(pa[2] - pb[2]);
    }
  }
  ASSERT_GT(either, 0u);
  EXPECT_GT(static_cast<double>(both) / either, 0.98) << "the same silhouettes and markers";
  EXPECT_LT(diff / (3.0 * a.width() * a.height()), 3.0) << "mean difference per channel (0..255)";
}

// ---------------------------------------------------------------------------------------------
// Helpers and bad input

TEST(Figures, CpuRasteriserDrawsASquareWithItsMarker) {
  std::vector<float> positions = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  std::vector<uint32_t> indices = {0, 1, 2, 0, 2, 3};
  std::vector<float> normals(12);
  ComputeVertexNormals(positions, indices, normals);
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(std::abs(normals[3 * i + 2]), 1.0f, 1e-6f);
  engine::RenderMesh mesh;
  mesh.positions = positions;
  mesh.normals = normals;
  mesh.indices = indices;
  std::vector<uint8_t> rgba(100 * 80 * 4);
  engine::Marker marker;
  marker.position = {0.5f, 0.5f, -3.0f};  // behind the square: drawn on top all the same
  marker.colour = {0, 0, 1, 1};
  engine::RenderFrame frame;
  frame.camera = engine::FrameBox({-2, -2, -1}, {2, 2, 1}, {0, 0, -1}, {0, 1, 0}, 100, 80, engine::Projection::Orthographic);
  frame.markers = std::span<const engine::Marker>(&marker, 1);
  frame.rgba = rgba;
  RasteriseCpu(mesh, frame, 100, 80);
  auto at = [&](glm::vec3 p) { return &rgba[(static_cast<size_t>(p.y) * 100 + static_cast<size_t>(p.x)) * 4]; };
  const uint8_t* centre = at(engine::ProjectToPixel(frame.camera, {-0.5f, -0.5f, 0}, 100, 80));
  EXPECT_LT(centre[0], 250);
  EXPECT_EQ(centre[0], centre[1]);
  const uint8_t* outside = at(engine::ProjectToPixel(frame.camera, {1.5f, 1.5f, 0}, 100, 80));
  EXPECT_EQ(outside[0], 255);
  const uint8_t* blue = at(engine::ProjectToPixel(frame.camera, marker.position, 100, 80));
  EXPECT_LE(blue[0], 5);
  EXPECT_GE(blue[2], 250);
  frame.rgba = std::span<uint8_t>(rgba).first(10);
  EXPECT_THROW(RasteriseCpu(mesh, frame, 100, 80), engine::RenderError);
}

TEST(Figures, AResultOfAnotherMeshOrAnUnwritableFolderIsAClearError) {
  const Scan& scan = RightHand();
  const fs::path dir = TestDir();
  LandmarkResult wrong = scan.result;
  wrong.diagnostics.tip_vertex[2] = static_cast<uint32_t>(scan.mesh.vertex_count() + 5);
  try {
    WriteFigures(dir, scan.mesh.positions, scan.mesh.indices, wrong, nullptr, SmallOptions());
    FAIL() << "a tip outside the mesh was accepted";
  } catch (const FigureError& e) {
    EXPECT_NE(std::string(e.what()).find("middle tip"), std::string::npos) << e.what();
  }
  LandmarkResult no_profile = scan.result;
  no_profile.diagnostics.fingers[1].t_max.clear();
  EXPECT_THROW(WriteFigures(dir, scan.mesh.positions, scan.mesh.indices, no_profile, nullptr, SmallOptions()),
               FigureError);
  EXPECT_TRUE(fs::is_empty(dir)) << "nothing written for bad input";
  // A file where the folder should be.
  std::ofstream(dir / "taken") << "x";
  try {
    WriteFigures(dir / "taken", scan.mesh.positions, scan.mesh.indices, scan.result, nullptr, SmallOptions());
    FAIL() << "a file was taken for a folder";
  } catch (const FigureError& e) {
    EXPECT_NE(std::string(e.what()).find("taken"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace handrig::figures
