#include "tools/synth/skeleton.h"

#include <algorithm>
#include <cmath>

#include "compute/hand_proportions.h"
#include "tools/synth/hand_sdf.h"
#include "tools/synth/random.h"

namespace handrig::synth {
namespace {

using glm::dvec3;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Bone lengths of the reference hand (compute/hand_proportions.h, the table the landmark priors
// and the default playback skeleton use too).
constexpr const auto& kLengths = kReferenceBoneLengthsMm;

// The middle ray lies on the z axis: wrist joint -> middle CMC is the carpus.
constexpr double kMiddleCmcZ = kReferenceCarpusMm;

// MCP heads (x lateral, z axial) on an arc with the middle most distal and the little finger
// 13.5 mm proximal of it, ~19-22 mm apart; CMC x where the metacarpal bases sit on the distal carpal row (the
// CMC z follows from the metacarpal length). Nominal 185 mm hand, breadth ~0.46 x length.
struct RayLayout {
  double mcp_x, mcp_z, cmc_x;
};
constexpr std::array<RayLayout, kFingerCount> kRays = {{
    {0.0, 0.0, 0.0},                         // thumb: placed separately
    {22.0, 88.5, 11.0},                      // index
    {0.0, kMiddleCmcZ + kLengths[2].metacarpal, 0.0},  // middle (26 + 65 = 91)
    {-19.5, 85.5, -10.0},                    // ring
    {-38.5, 77.5, -19.0},                    // little
}};

// Thumb: the trapeziometacarpal joint radial and palmar of the index base; the metacarpal
// points about 40 deg from z towards +x and 26 deg towards palmar; the phalanges turn back
// towards the fingers (az 12 deg less) and rise 8 deg dorsally, so the relaxed thumb hangs a
// little below the palm. The thumb nail faces radially and
// a little dorsally (its dorsal direction is 60 deg from +y towards +x).
constexpr dvec3 kThumbCmc = {19.0, -8.0, 14.0};
constexpr double kThumbAzimuthDeg = 40.0;        // + 0.4 x spread
constexpr double kThumbElevationDeg = 26.0;      // towards -y
constexpr double kThumbPhalanxTurnDeg = 12.0;    // phalanges' azimuth below the metacarpal's
constexpr double kThumbPhalanxElevationDeg = -8.0;  // rising back dorsally
constexpr double kThumbNailTiltDeg = 60.0;
// Adducted (--thumb-adduction 1): the metacarpal closer to the index ray and nearly in the palm
// plane, the phalanges parallel to the index finger, lying along the radial side of its
// metacarpal head and proximal phalanx (the thumb's axis ~20 mm radial-palmar of the index's).
constexpr double kThumbAdductedAzimuthDeg = 25.0;
constexpr double kThumbAdductedElevationDeg = 4.0;
constexpr double kThumbAdductedTurnDeg = 18.0;
constexpr double kThumbAdductedPhalanxElevationDeg = 0.0;


// Abduction per finger, in units of the spread (index-middle angle). Ratios from the mean
// maximal abduction angles between neighbours (index-middle 17, middle-ring 14, ring-little
// 32 deg; Chatzioglou, Pinar, Govsa, Anat Cell Biol 57(2):172-182, 2024).
constexpr std::array<double, kFingerCount> kAbductionPerSpread = {0.0, 1.0, 0.0, -0.85, -2.7};

// Neighbouring fingers diverge by at least this much whatever the spread and the jitter: held
// together, real fingers touch and there is no web between them to find.
constexpr double kMinDivergenceDeg = 2.0;

// Flexion of each joint in units of the flexion parameter: MCP, PIP, DIP (thumb: MCP, IP).
constexpr std::array<double, 3> kFingerFlexion = {0.8, 1.0, 0.6};
constexpr std::array<double, 2> kThumbFlexion = {0.4, 0.5};

dvec3 Orthonormal(const dvec3& v, const dvec3& axis) { return glm::normalize(v - glm::dot(v, axis) * axis); }

dvec3 Direction(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * kDeg, el = elevation_deg * kDeg;
  return {std::cos(el) * std::sin(az), -std::sin(el), std::cos(el) * std::cos(az)};
}

// Flexion: rotate the (axis, dorsal) pair about the lateral axis, the axis moving towards -dorsal.
void Flex(dvec3& axis, dvec3& dorsal, double angle_deg) {
  const double c = std::cos(angle_deg * kDeg), s = std::sin(angle_deg * kDeg);
  const dvec3 a = c * axis - s * dorsal;
  const dvec3 d = s * axis + c * dorsal;
  axis = glm::normalize(a);
  dorsal = Orthonormal(d, axis);
}

}  // namespace

std::array<double, kJointCount> NominalBoneLengthsMm() {
  std::array<double, kJointCount> out{};
  for (int f = 0; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    const FingerBoneLengths& l = kLengths[f];
    if (f == 0) {
      out[first] = l.metacarpal;
      out[first + 1] = l.proximal;
      out[first + 2] = l.distal;
    } else {
      out[first] = l.metacarpal;
      out[first + 1] = l.proximal;
      out[first + 2] = l.middle;
      out[first + 3] = l.distal;
    }
  }
  return out;
}

HandSkeleton BuildSkeleton(const HandParams& params, double lateral_scale) {
  HandSkeleton sk;
  const double s = params.length_mm / kNominalLengthMm;
  const double w = lateral_scale;
  sk.length_scale = s;
  sk.lateral_scale = w;
  const auto nominal = NominalBoneLengthsMm();
  // Individual proportions: each bone scaled by its own factor, from a stream of its own so that
  // the pose and the noise stay those of the seed.
  std::array<double, kJointCount> factor;
  factor.fill(1.0);
  if (params.bone_variation_pct > 0.0) {
    Random bones(StreamSeed(params.seed, Stream::Bones));
    const double v = params.bone_variation_pct / 100.0;
    for (int j = 0; j < kJointCount; ++j) {
      if (nominal[j] > 0.0) factor[j] = 1.0 + bones.Uniform(-v, v);
    }
  }
  for (int j = 0; j < kJointCount; ++j) sk.bone_length[j] = nominal[j] * s * factor[j];

  // Small per-finger variation of the pose, drawn in a fixed order from the pose stream.
  Random rng(StreamSeed(params.seed, Stream::Pose));
  std::array<double, kFingerCount> abduction_jitter{}, flexion_jitter{};
  for (int f = 0; f < kFingerCount; ++f) {
    abduction_jitter[f] = rng.Gaussian() * (f == 2 ? 0.5 : 1.0);  // deg
    flexion_jitter[f] = rng.Uniform(0.8, 1.2);
  }
  const double thumb_az_jitter = rng.Gaussian() * 1.5;
  const double thumb_el_jitter = rng.Gaussian() * 1.5;

  sk.joints[0] = dvec3(0.0);  // wrist: the radiocarpal joint centre is the origin

  // Abduction per finger (positive towards the thumb), neighbours kept apart from the middle out.
  std::array<double, kFingerCount> abduction{};
  for (int f = 1; f < kFingerCount; ++f) abduction[f] = kAbductionPerSpread[f] * params.spread_deg + abduction_jitter[f];
  abduction[1] = std::max(abduction[1], abduction[2] + kMinDivergenceDeg);
  abduction[3] = std::min(abduction[3], abduction[2] - kMinDivergenceDeg);
  abduction[4] = std::min(abduction[4], abduction[3] - kMinDivergenceDeg);

  // MCP of each finger on the arc, its CMC a metacarpal's length proximal: a varied metacarpal
  // moves its base within the carpus, so the knuckles and the webs keep their order.
  std::array<dvec3, kFingerCount> mcps{}, cmcs{};
  for (int f = 1; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    const RayLayout& ray = kRays[f];
    mcps[f] = {ray.mcp_x * w, 0.0, ray.mcp_z * s};
    const double dx = (ray.mcp_x - ray.cmc_x) * w;
    const double len = sk.bone_length[first];
    cmcs[f] = {ray.cmc_x * w, 0.0, mcps[f].z - std::sqrt(len * len - dx * dx)};
  }
  auto proximal_flexion = [&](int f) { return kFingerFlexion[0] * params.flexion_deg * flexion_jitter[f]; };

  if (params.touching) {
    // Each finger turned towards its neighbour (from the middle out) until the middle of its
    // middle phalanx lies a half-width plus a half-width from the neighbour's bones, less the
    // overlap: the fingers converge gently, so the slot between the proximal phalanges (and
    // the web at its end) stays open and they meet from the PIPs on. The phalanges are taken
    // straight on (the contact is what matters, not where exactly along the finger).
    auto point_of = [&](int f, double az, double along_middle) {
      const int mcp = FingerFirstJoint(static_cast<Finger>(f)) + 1;
      dvec3 axis = Direction(az, 0.0), dorsal = {0.0, 1.0, 0.0};
      Flex(axis, dorsal, proximal_flexion(f));
      return mcps[f] + (sk.bone_length[mcp] + along_middle * sk.bone_length[mcp + 1]) * axis;
    };
    auto touch = [&](int f, int neighbour) {
      auto half_width = [](int g) {
        return 0.5 * (FingerHalfWidthMm(static_cast<Finger>(g), 1) + FingerHalfWidthMm(static_cast<Finger>(g), 2));
      };
      const double gap = (half_width(f) + half_width(neighbour)) * w - kTouchOverlapMm * s;
      const dvec3 a = mcps[neighbour], b = point_of(neighbour, abduction[neighbour], 1.0);
      auto distance = [&](const dvec3& p) {
        const double t = std::clamp(glm::dot(p - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
        return glm::distance(p, a + t * (b - a));
      };
      // Turned towards the neighbour (the thumb side is +x, positive abduction) the distance
      // shrinks monotonically: bisect between parallel (apart) and 30 deg (crossed over).
      const double towards = f < neighbour ? -1.0 : 1.0;
      double apart = abduction[neighbour], crossed = abduction[neighbour] + towards * 30.0;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (apart + crossed);
        (distance(point_of(f, mid, 0.5)) < gap ? crossed : apart) = mid;
      }
      abduction[f] = crossed;
    };
    abduction[2] = abduction_jitter[2];
    touch(1, 2);
    touch(3, 2);
    touch(4, 3);
  }

  // Index..little: CMC on the carpal row, MCP on the arc, then the phalanges by FK.
  for (int f = 1; f < kFingerCount; ++f) {
    const int first = FingerFirstJoint(static_cast<Finger>(f));
    const dvec3 mcp = mcps[f], cmc = cmcs[f];
    sk.joints[first] = cmc;
    sk.joints[first + 1] = mcp;
    sk.bone_axis[first] = glm::normalize(mcp - cmc);
    sk.bone_dorsal[first] = Orthonormal({0.0, 1.0, 0.0}, sk.bone_axis[first]);

    dvec3 axis = Direction(abduction[f], 0.0);
    dvec3 dorsal = {0.0, 1.0, 0.0};
    dvec3 p = mcp;
    for (int b = 0; b < 3; ++b) {
      Flex(axis, dorsal, b == 0 ? proximal_flexion(f) : kFingerFlexion[b] * params.flexion_deg * flexion_jitter[f]);
      const int j = first + 1 + b;
      sk.bone_axis[j] = axis;
      sk.bone_dorsal[j] = dorsal;
      p += sk.bone_length[j] * axis;
      sk.joints[j + 1] = p;
    }
  }

  // Thumb: CMC, metacarpal direction, then MCP and IP flexion towards the thumb's palmar side.
  {
    const int first = FingerFirstJoint(Finger::Thumb);
    const dvec3 cmc = {kThumbCmc.x * w, kThumbCmc.y * w, kThumbCmc.z * s};
    const double t = params.thumb_adduction;
    auto blend = [t](double abducted, double adducted) { return t == 0.0 ? abducted : abducted + t * (adducted - abducted); };
    const double az = blend(kThumbAzimuthDeg + 0.4 * params.spread_deg, kThumbAdductedAzimuthDeg) + thumb_az_jitter;
    const double el = blend(kThumbElevationDeg, kThumbAdductedElevationDeg) + thumb_el_jitter;
    const double turn = blend(kThumbPhalanxTurnDeg, kThumbAdductedTurnDeg);
    const double phalanx_el = blend(kThumbPhalanxElevationDeg, kThumbAdductedPhalanxElevationDeg);
    const dvec3 nail = {std::sin(kThumbNailTiltDeg * kDeg), std::cos(kThumbNailTiltDeg * kDeg), 0.0};
    sk.joints[first] = cmc;
    sk.bone_axis[first] = Direction(az, el);
    sk.bone_dorsal[first] = Orthonormal(nail, sk.bone_axis[first]);
    dvec3 p = cmc + sk.bone_length[first] * sk.bone_axis[first];
    sk.joints[first + 1] = p;
    dvec3 axis = Direction(az - turn, phalanx_el);
    dvec3 dorsal = Orthonormal(nail, axis);
    for (int b = 0; b < 2; ++b) {
      Flex(axis, dorsal, kThumbFlexion[b] * params.flexion_deg * flexion_jitter[0]);
      const int j = first + 1 + b;
      sk.bone_axis[j] = axis;
      sk.bone_dorsal[j] = dorsal;
      p += sk.bone_length[j] * axis;
      sk.joints[j + 1] = p;
    }
  }
  return sk;
}

::handrig::HandSkeleton JointSkeleton(const HandSkeleton& skeleton, Handedness hand) {
  std::array<dvec3, kJointCount> p = skeleton.joints;
  if (hand == Handedness::Left) {
    for (dvec3& q : p) q.x = -q.x;
  }
  return BuildRestFrames(p, hand);
}

}  // namespace handrig::synth
