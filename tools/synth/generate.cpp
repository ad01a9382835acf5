#include "tools/synth/generate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "tools/synth/landmark_truth.h"
#include "tools/synth/loop_subdivision.h"
#include "tools/synth/random.h"
#include "tools/synth/scan_noise.h"
#include "tools/synth/sparse_marching_cubes.h"
#include "core/parallel_for.h"

namespace handrig::synth {
namespace {

using Clock = std::chrono::steady_clock;
using glm::dvec3;
using glm::dmat4;

double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kTwoHandsGapMm = 40.0;

// Cell size for a vertex target: marching cubes puts about one vertex per crossed cell edge, so
// the count scales as area / spacing^2. Two pilot passes (vertex counts only) measure that
// constant on this very surface; the second, finer one resolves the small details too.
double ChooseSpacing(const DistanceField& field, std::optional<double> cut_z, size_t target, double first_guess,
                     int threads) {
  double h = first_guess;
  double n = static_cast<double>(CountSurfaceVertices(field, MakeGrid(field, h, cut_z), threads));
  const double pilot = std::clamp(static_cast<double>(target) / 4.0, 5'000.0, 100'000.0);
  h *= std::sqrt(n / pilot);
  n = static_cast<double>(CountSurfaceVertices(field, MakeGrid(field, h, cut_z), threads));
  return h * std::sqrt(n / static_cast<double>(target));
}

struct CanonicalMesh {
  io::Mesh mesh;
  double spacing = 0.0;
};

// Each vertex moved onto the field's zero set by Newton steps along its numerical gradient;
// vertices on an open cut (z = cut_z) move within the cut plane, so the cut stays flat.
void ProjectOntoSurface(io::Mesh& mesh, const DistanceField& field, std::optional<double> cut_z, int threads) {
  constexpr size_t kChunk = 4096;
  const size_t n = mesh.vertex_count();
  ParallelForEach((n + kChunk - 1) / kChunk, static_cast<unsigned>(std::max(threads, 1)), [&](size_t chunk, int) {
    for (size_t v = chunk * kChunk; v < std::min(n, (chunk + 1) * kChunk); ++v) {
      glm::vec3 p(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]);
      const bool on_cut = cut_z && std::fabs(p.z - static_cast<float>(*cut_z)) < 1e-3f;
      for (int it = 0; it < 4; ++it) {
        const float f = field.Value(p);
        if (std::fabs(f) < 1e-4f) break;
        constexpr float h = 0.02f;
        glm::vec3 g;
        for (int d = 0; d < 3; ++d) {
          glm::vec3 a = p, b = p;
          a[d] += h;
          b[d] -= h;
          g[d] = (field.Value(a) - field.Value(b)) / (2.0f * h);
        }
        if (on_cut) g.z = 0.0f;
        const float gg = glm::dot(g, g);
        if (gg < 1e-8f) break;
        glm::vec3 step = f * g / gg;
        if (glm::length(step) > 2.0f) step *= 2.0f / glm::length(step);
        p -= step;
      }
      for (int d = 0; d < 3; ++d) mesh.positions[3 * v + d] = p[d];
    }
  });
}

CanonicalMesh MeshField(const DistanceField& field, std::optional<double> cut_z, size_t target, double first_guess,
                        const HandParams& params, uint64_t noise_seed, GenerationTimings& timings) {
  const auto t0 = Clock::now();
  CanonicalMesh out;
  // Low-polygon: a coarse mesh of N to 4N vertices, Loop-subdivided to the target and put back
  // on the surface (Loop shrinks convex parts), keeping the coarse mesh's uneven density.
  int levels = 0;
  if (params.low_poly_vertices > 0) {
    while (static_cast<double>(target) / std::pow(4.0, levels + 1) >= static_cast<double>(params.low_poly_vertices)) ++levels;
    levels = std::max(levels, 1);
  }
  const size_t mesh_target = std::max<size_t>(static_cast<size_t>(static_cast<double>(target) / std::pow(4.0, levels)), 200);
  out.spacing = ChooseSpacing(field, cut_z, mesh_target, levels ? first_guess * std::pow(2.0, levels) : first_guess,
                              params.threads);
  out.mesh = ExtractSurface(field, MakeGrid(field, out.spacing, cut_z), params.threads);
  if (levels > 0) {
    for (int i = 0; i < levels; ++i) out.mesh = LoopSubdivide(out.mesh);
    ProjectOntoSurface(out.mesh, field, cut_z, params.threads);
  }
  const auto t1 = Clock::now();
  AddNormalNoise(out.mesh, params.noise_mm, noise_seed);
  const auto t2 = Clock::now();
  timings.mesh_ms += Ms(t0, t1);
  timings.noise_ms += Ms(t1, t2);
  return out;
}

void MirrorX(io::Mesh& mesh) {
  for (size_t v = 0; v < mesh.vertex_count(); ++v) mesh.positions[3 * v] = -mesh.positions[3 * v];
  for (size_t t = 0; t < mesh.triangle_count(); ++t) std::swap(mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]);
}

void Append(io::Mesh& to, const io::Mesh& from, const dvec3& offset) {
  const uint32_t base = static_cast<uint32_t>(to.vertex_count());
  for (size_t v = 0; v < from.vertex_count(); ++v) {
    for (int d = 0; d < 3; ++d) to.positions.push_back(static_cast<float>(from.positions[3 * v + d] + offset[d]));
  }
  for (uint32_t i : from.indices) to.indices.push_back(base + i);
}

void Transform(io::Mesh& mesh, const dmat4& m) {
  if (m == dmat4(1.0)) return;  // bit-exact paper orientation in millimetres
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    float* p = &mesh.positions[3 * v];
    const glm::dvec4 q = m * glm::dvec4(p[0], p[1], p[2], 1.0);
    p[0] = static_cast<float>(q.x);
    p[1] = static_cast<float>(q.y);
    p[2] = static_cast<float>(q.z);
  }
}

dvec3 Apply(const dmat4& m, const dvec3& p) { return dvec3(m * glm::dvec4(p, 1.0)); }

double XExtent(const io::Mesh& mesh, bool max) {
  double v = max ? -1e300 : 1e300;
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    v = max ? std::max(v, double(mesh.positions[3 * i])) : std::min(v, double(mesh.positions[3 * i]));
  }
  return v;
}

nlohmann::ordered_json Vec(const dvec3& v) { return nlohmann::ordered_json::array({v.x, v.y, v.z}); }

}  // namespace

// With --web the fingers join the palm by a fillet of this share of the default width: the
// default fillet alone puts the margins ~0.37 along, too far for the low end of the range.
constexpr double kWebBlendScale = 0.4;

double RootInsetMm(const HandParams& params, const HandSkeleton& skeleton) {
  return params.touching ? kTouchRootInsetMm * skeleton.length_scale : 0.0;
}

HandShape BuildHandShape(const HandParams& params) {
  if (const JobCheck c = params.Validate(); !c) throw ParamError(c.why);
  const double target = params.EffectiveBreadthMm();
  const double s = params.length_mm / kNominalLengthMm;
  auto measure = [&](double lateral) {
    const HandSkeleton sk = BuildSkeleton(params, lateral);
    return MeasureBreadth(HandSdf(sk, params.forearm_mm, !params.smooth), sk).breadth_mm;
  };
  // The surface breadth grows almost linearly with the lateral scale: a few secant steps.
  double l0 = s * target / (0.46 * params.length_mm);
  double b0 = measure(l0);
  double l1 = l0 * target / b0;
  double b1 = measure(l1);
  for (int i = 0; i < 8 && std::fabs(b1 - target) > 0.01; ++i) {
    const double l2 = (b1 != b0) ? l1 + (target - b1) * (l1 - l0) / (b1 - b0) : l1 * target / b1;
    l0 = l1;
    b0 = b1;
    l1 = l2;
    b1 = measure(l1);
  }
  HandSkeleton sk = BuildSkeleton(params, l1);
  WebPads pads;
  // Touching fingers leave only a narrow slot, which the default fillet would close.
  if (params.touching) pads.web_blend_scale = kWebBlendScale;
  if (params.web_fraction > 0.0) {
    // The pads between the fingers are what carries a web distally (the breadth beside the
    // index and little MCPs does not see them): bisect each one's reach until its web margin
    // lies where asked, all three at once.
    pads.crease_fraction = params.web_fraction;
    pads.web_blend_scale = kWebBlendScale;
    std::array<double, 3> lo, hi;
    pads.span = true;
    lo.fill(-1.0);
    hi.fill(1.5);
    for (int i = 0; i < 24; ++i) {
      for (int w = 0; w < 3; ++w) pads.reach[w] = 0.5 * (lo[w] + hi[w]);
      const HandSdf trial(sk, params.forearm_mm, !params.smooth, pads);
      const auto webs = InterFingerWebs(InsetField(trial, RootInsetMm(params, sk)), sk);
      for (int w = 0; w < 3; ++w) (WebFraction(sk, w, webs[w]) < params.web_fraction ? lo[w] : hi[w]) = pads.reach[w];
    }
    for (int w = 0; w < 3; ++w) pads.reach[w] = 0.5 * (lo[w] + hi[w]);
    const HandSdf solved(sk, params.forearm_mm, !params.smooth, pads);
    const auto webs = InterFingerWebs(InsetField(solved, RootInsetMm(params, sk)), sk);
    for (int w = 0; w < 3; ++w) {
      const double got = WebFraction(sk, w, webs[w]);
      if (std::fabs(got - params.web_fraction) > 0.01 && !params.web_fraction_or_nearest) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "web = %g: this hand's web %d comes no nearer than %.3f of the proximal phalanx (its pad's range)",
                      params.web_fraction, w, got);
        throw ParamError(buf);
      }
    }
  }
  HandSdf field(sk, params.forearm_mm, !params.smooth, pads);
  return HandShape{sk, std::move(field), pads};
}

dmat4 PaperToOutput(const HandParams& params) {
  dmat4 rotation(1.0);
  dvec3 translation(0.0);
  if (params.orientation == OrientationMode::Random) {
    // Uniform rotation (Shoemake's quaternion from three uniforms), translation uniform in a
    // 500 mm ball.
    Random rng(StreamSeed(params.seed, Stream::Orientation));
    const double u1 = rng.Uniform(), u2 = rng.Uniform(), u3 = rng.Uniform();
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    const glm::dquat q(b * std::cos(2.0 * kPi * u3), a * std::sin(2.0 * kPi * u2), a * std::cos(2.0 * kPi * u2),
                       b * std::sin(2.0 * kPi * u3));
    rotation = glm::mat4_cast(glm::normalize(q));
    do {
      translation = {rng.Uniform(-1.0, 1.0), rng.Uniform(-1.0, 1.0), rng.Uniform(-1.0, 1.0)};
    } while (glm::dot(translation, translation) > 1.0);
    translation *= 500.0;
  } else if (params.orientation == OrientationMode::Euler) {
    const dvec3 e = params.euler_deg * kDeg;
    rotation = glm::rotate(dmat4(1.0), e.z, {0.0, 0.0, 1.0}) * glm::rotate(dmat4(1.0), e.y, {0.0, 1.0, 0.0}) *
               glm::rotate(dmat4(1.0), e.x, {1.0, 0.0, 0.0});
  }
  dmat4 m = glm::translate(dmat4(1.0), translation) * rotation;
  const double scale = 1.0 / MillimetresPerUnit(params.units);
  if (scale != 1.0) m = glm::scale(dmat4(1.0), dvec3(scale)) * m;
  return m;
}

GeneratedHand GenerateHand(const HandParams& params) {
  if (const JobCheck c = params.Validate(); !c) throw ParamError(c.why);
  const auto t_start = Clock::now();
  GeneratedHand out;
  out.paper_to_output = PaperToOutput(params);
  const uint64_t noise_seed = StreamSeed(params.seed, Stream::Noise);
  const bool left = params.hand == Handedness::Left;
  nlohmann::ordered_json gen = {
      {"tool", "handrig generate"},
      {"shape", std::string(ShapeName(params.shape))},
      {"hand", left ? "left" : "right"},
      {"length_mm", params.length_mm},
      {"breadth_mm", params.EffectiveBreadthMm()},
      {"spread_deg", params.spread_deg},
      {"flexion_deg", params.flexion_deg},
      {"noise_mm", params.noise_mm},
      {"target_vertices", params.target_vertices},
      {"forearm_mm", params.forearm_mm},
      {"cut", params.capped ? "capped" : "open"},
      {"smooth", params.smooth},
      {"bone_variation_pct", params.bone_variation_pct},
      {"web_fraction", params.web_fraction},
      {"thumb_adduction", params.thumb_adduction},
      {"touching", params.touching},
      {"low_poly_vertices", params.low_poly_vertices},
      {"orientation", OrientationName(params)},
      {"units", UnitsName(params.units)},
      {"seed", params.seed},
  };

  if (params.shape == Shape::Sphere) {
    // Hand-sized: about the volume of a hand, where a hand would be.
    const double r = 0.28 * params.length_mm;
    const SphereField field(glm::vec3(0.0f, 0.0f, static_cast<float>(0.45 * params.length_mm)), static_cast<float>(r));
    CanonicalMesh m = MeshField(field, std::nullopt, params.target_vertices, r / 12.0, params, noise_seed, out.timings);
    out.mesh = std::move(m.mesh);
    out.grid_spacing_mm = m.spacing;
    gen["sphere_radius_mm"] = r;
  } else {
    const auto t0 = Clock::now();
    HandShape shape = BuildHandShape(params);
    out.skeleton = shape.skeleton;
    out.cut_z_mm = -params.forearm_mm;
    out.timings.shape_ms = Ms(t0, Clock::now());
    const size_t target = params.shape == Shape::TwoHands ? params.target_vertices / 2 : params.target_vertices;
    // A capped cut is the hand's field intersected with the half-space above the cut (a flat,
    // watertight end); an open one is where the mesher's grid starts.
    const CappedField capped(shape.field, out.cut_z_mm);
    const DistanceField& field = params.capped ? static_cast<const DistanceField&>(capped) : shape.field;
    const std::optional<double> grid_cut = params.capped ? std::nullopt : std::optional<double>(out.cut_z_mm);
    CanonicalMesh m = MeshField(field, grid_cut, target, 2.0 * shape.skeleton.length_scale, params, noise_seed,
                                out.timings);
    out.grid_spacing_mm = m.spacing;
    out.mesh = std::move(m.mesh);
    if (left) MirrorX(out.mesh);

    if (params.shape == Shape::TwoHands) {
      // The other hand of a different person-day (another seed), mirrored, thumb towards thumb.
      HandParams other = params;
      other.seed = StreamSeed(params.seed, Stream::SecondHand);
      const auto t1 = Clock::now();
      HandShape second = BuildHandShape(other);
      out.timings.shape_ms += Ms(t1, Clock::now());
      const CappedField capped2(second.field, out.cut_z_mm);
      const DistanceField& field2 = params.capped ? static_cast<const DistanceField&>(capped2) : second.field;
      CanonicalMesh m2 = MeshField(field2, grid_cut, target, 2.0 * second.skeleton.length_scale, other,
                                   StreamSeed(other.seed, Stream::Noise), out.timings);
      if (!left) MirrorX(m2.mesh);
      const double first_thumb_side = left ? XExtent(out.mesh, false) : XExtent(out.mesh, true);
      const double second_thumb_side = left ? XExtent(m2.mesh, true) : XExtent(m2.mesh, false);
      const double shift = left ? first_thumb_side - kTwoHandsGapMm - second_thumb_side
                                : first_thumb_side + kTwoHandsGapMm - second_thumb_side;
      Append(out.mesh, m2.mesh, {shift, 0.0, 0.0});
      gen["second_hand_seed"] = other.seed;
      gen["gap_mm"] = kTwoHandsGapMm;
    } else {
      // Ground truth on the final field, in the canonical frame, then mirrored and placed.
      const auto t2 = Clock::now();
      // Touching fingers: where the slot between two is narrower than usual, a deeper inset.
      double inset = RootInsetMm(params, shape.skeleton);
      CanonicalRoots roots;
      for (int attempt = 0;; ++attempt) {
        try {
          roots = FindRoots(InsetField(shape.field, inset), shape.skeleton);
          break;
        } catch (const std::runtime_error&) {
          if (!params.touching || attempt == 3) throw;
          inset += RootInsetMm(params, shape.skeleton);
        }
      }
      gen["root_inset_mm"] = inset;
      const BreadthPoints breadth = MeasureBreadth(shape.field, shape.skeleton);
      const dmat4 mirror = left ? glm::scale(dmat4(1.0), dvec3(-1.0, 1.0, 1.0)) : dmat4(1.0);
      const dmat4 to_output = out.paper_to_output * mirror;
      HandLandmarks truth;
      truth.units = params.units;
      truth.hand = params.hand;
      const auto& J = shape.skeleton.joints;
      for (int j = 0; j < kJointCount; ++j) truth.joints[j] = Apply(to_output, J[j]);
      for (int f = 0; f < kFingerCount; ++f) {
        truth.fingers[f].tip = Apply(to_output, J[FingerTipJoint(static_cast<Finger>(f))]);
        for (int r = 0; r < 2; ++r) truth.fingers[f].roots[r] = Apply(to_output, roots.roots[f][r]);
      }
      truth.to_paper_frame = glm::inverse(out.paper_to_output);
      truth.measurements_mm["hand_length"] =
          glm::distance(J[FingerTipJoint(Finger::Middle)], J[JointIndex(Joint::Wrist)]);
      truth.measurements_mm["hand_breadth"] = breadth.breadth_mm;
      for (int f = 0; f < kFingerCount; ++f) {
        const dvec3 mid = 0.5 * (roots.roots[f][0] + roots.roots[f][1]);
        truth.measurements_mm[std::string(kFingerNames[f]) + "_length"] =
            glm::distance(J[FingerTipJoint(static_cast<Finger>(f))], mid);
      }
      out.truth = truth;
      out.timings.truth_ms = Ms(t2, Clock::now());

      nlohmann::ordered_json bones = nlohmann::ordered_json::object();
      for (int j = 0; j < kJointCount; ++j) {
        if (shape.skeleton.bone_length[j] > 0.0) bones[std::string(kJointNames[j])] = shape.skeleton.bone_length[j];
      }
      gen["bone_lengths_mm"] = bones;
      gen["bone_lengths_note"] = "keyed by the joint each bone starts at";
      nlohmann::ordered_json webs = nlohmann::ordered_json::array();
      const std::array<dvec3, 3> web_points = {roots.index_middle_web, roots.middle_ring_web, roots.ring_little_web};
      for (int w = 0; w < 3; ++w) webs.push_back(WebFraction(shape.skeleton, w, web_points[w]));
      gen["web_fractions"] = webs;
      gen["web_fractions_note"] = "index-middle, middle-ring, ring-little: web distal of the MCPs over the proximal phalanx";
      gen["length_scale"] = shape.skeleton.length_scale;
      gen["lateral_scale"] = shape.skeleton.lateral_scale;
      gen["breadth_points_paper_mm"] = {{"radial", Vec(breadth.radial)}, {"ulnar", Vec(breadth.ulnar)}};
      gen["roots_definition"] =
          "webs: first outside point walking distally along the bisector of the two proximal phalanx axes in the "
          "palm mid-plane (thumb-index: in the plane of the two MCPs and their distal joints' midpoint); outer roots "
          "(thumb radial, little ulnar): from the point of the finger's bone chain closest to the neighbouring web, "
          "perpendicular to that bone and away from the web, to the contour";
    }
    gen["cut_plane_z_paper_mm"] = out.cut_z_mm;
  }

  Transform(out.mesh, out.paper_to_output);
  out.timings.total_ms = Ms(t_start, Clock::now());
  gen["grid_spacing_mm"] = out.grid_spacing_mm;
  gen["vertices"] = out.mesh.vertex_count();
  gen["triangles"] = out.mesh.triangle_count();
  out.generator_json = gen.dump();
  return out;
}

}  // namespace handrig::synth
