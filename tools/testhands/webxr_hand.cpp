#include "tools/testhands/webxr_hand.h"

#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "io/gltf/hand_model_glb.h"
#include "tools/synth/loop_subdivision.h"
#include "tools/synth/random.h"
#include "tools/synth/scan_noise.h"
#include "tools/testhands/mesh_edit.h"

namespace handrig::testhands {
namespace {

using glm::dvec3;

// One vertex per distinct position (exact bits): the file splits vertices along its UV seams.
// first[i]: the file's first vertex at welded vertex i (its skin weights).
io::Mesh Weld(const io::ModelMesh& m, std::vector<uint32_t>& first) {
  io::Mesh out;
  std::map<std::array<uint32_t, 3>, uint32_t> ids;
  std::vector<uint32_t> remap(m.vertex_count());
  for (size_t i = 0; i < m.vertex_count(); ++i) {
    std::array<uint32_t, 3> key;
    std::memcpy(key.data(), &m.positions[3 * i], sizeof(key));
    auto [it, fresh] = ids.try_emplace(key, static_cast<uint32_t>(out.positions.size() / 3));
    if (fresh) {
      out.positions.insert(out.positions.end(), &m.positions[3 * i], &m.positions[3 * i + 3]);
      first.push_back(static_cast<uint32_t>(i));
    }
    remap[i] = it->second;
  }
  out.indices.reserve(m.indices.size());
  for (uint32_t v : m.indices) out.indices.push_back(remap[v]);
  return out;
}

glm::dmat4 RotationAbout(const dvec3& centre, const dvec3& axis, double degrees) {
  return glm::translate(glm::dmat4(1.0), centre) * glm::rotate(glm::dmat4(1.0), glm::radians(degrees), axis) *
         glm::translate(glm::dmat4(1.0), -centre);
}

// Each joint's skinning transform (bind-pose point -> posed point) in the paper frame: the
// fingers flexed and spread at their joints, each rotation carried by its parents' (forward
// kinematics). Node k moves the bone from joint k to its child, as the skin's weights mean.
std::array<glm::dmat4, kJointCount> PoseTransforms(const std::array<dvec3, kJointCount>& b, double flex, double spread) {
  std::array<glm::dmat4, kJointCount> s;
  s.fill(glm::dmat4(1.0));
  for (int f = 1; f < kFingerCount; ++f) {
    const int m = FingerFirstJoint(static_cast<Finger>(f)), tip = FingerTipJoint(static_cast<Finger>(f));
    // Flexion about the finger's own lateral axis (y is dorsal: +angle bends the tip palmar).
    const dvec3 lateral = glm::normalize(glm::cross(dvec3(0, 1, 0), b[tip] - b[m + 1]));
    const double side = f == 2 ? 0.0 : (b[m + 1].x > b[11].x ? 1.0 : -1.0) * (f == 4 ? 1.5 : 1.0);
    s[m + 1] = RotationAbout(b[m + 1], dvec3(0, 1, 0), side * spread) * RotationAbout(b[m + 1], lateral, flex);
    s[m + 2] = s[m + 1] * RotationAbout(b[m + 2], lateral, flex);
    s[m + 3] = s[m + 2] * RotationAbout(b[m + 3], lateral, flex);
    s[tip] = s[m + 3];
  }
  return s;
}

// The extreme point of the finger along its distal direction (DIP -> tip joint), among the
// vertices within `radius` of the tip joint: the surface tip handrig's tips are scored against.
dvec3 SurfaceTip(const io::Mesh& m, const dvec3& dip, const dvec3& tip, double radius) {
  const dvec3 d = glm::normalize(tip - dip);
  dvec3 best = tip;
  double best_s = -INFINITY;
  for (size_t i = 0; i < m.vertex_count(); ++i) {
    const dvec3 p(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
    if (glm::length(p - tip) > radius) continue;
    if (glm::dot(p, d) > best_s) best_s = glm::dot(p, d), best = p;
  }
  return best;
}

}  // namespace

WebXRHandModel LoadWebXRHand(const std::string& path, Handedness hand) {
  const io::HandModel model = io::ReadHandModelGlb(path);
  WebXRHandModel out;
  out.hand = hand;
  std::vector<uint32_t> first;
  out.mesh = Weld(model.mesh, first);
  for (uint32_t i : first) {
    std::array<uint16_t, 4> jj;
    std::array<float, 4> ww;
    for (int c = 0; c < 4; ++c) jj[c] = model.mesh.joints[4 * i + c], ww[c] = model.mesh.weights[4 * i + c];
    out.skin_joints.push_back(jj);
    out.skin_weights.push_back(ww);
  }
  for (float& v : out.mesh.positions) v *= 1000.0f;  // metres -> mm
  if (!BoundaryLoops(out.mesh).empty()) throw std::runtime_error(path + ": the welded mesh is not closed");
  // Joint world transforms from the node hierarchy (parents come first in WebXR order), checked
  // against the inverse bind matrices: equal means the mesh as stored is the bind pose.
  std::array<glm::dmat4, kJointCount> world;
  for (int k = 0; k < kJointCount; ++k) {
    const io::ModelJoint& j = model.joints[k];
    const glm::dquat q(j.rotation[3], j.rotation[0], j.rotation[1], j.rotation[2]);
    const glm::dmat4 local =
        glm::translate(glm::dmat4(1.0), dvec3(j.translation[0], j.translation[1], j.translation[2])) * glm::mat4_cast(q);
    world[k] = j.parent >= 0 ? world[j.parent] * local : local;
    const glm::dmat4 bind = glm::inverse(glm::dmat4(glm::make_mat4(j.inverse_bind.data())));
    out.joints_mm[k] = 1000.0 * dvec3(world[k][3]);
    out.bind_pose_mismatch_mm = std::max(out.bind_pose_mismatch_mm, 1000.0 * glm::length(dvec3(bind[3]) - dvec3(world[k][3])));
  }
  if (out.bind_pose_mismatch_mm > 0.01) {
    throw std::runtime_error(path + ": the joint nodes are not in the bind pose (" + std::to_string(out.bind_pose_mismatch_mm) +
                             " mm from their inverse bind matrices): the mesh would need skinning first");
  }
  return out;
}

glm::dmat4 WebXRPaperFrame(const std::array<dvec3, kJointCount>& j, Handedness hand) {
  const dvec3 z = glm::normalize(j[11] - j[0]);
  dvec3 x = j[6] - j[21];
  x = glm::normalize(x - glm::dot(x, z) * z);
  if (hand == Handedness::Left) x = -x;
  const dvec3 y = glm::cross(z, x);
  glm::dmat4 r(1.0);
  for (int c = 0; c < 3; ++c) r[c] = glm::dvec4(x[c], y[c], z[c], 0.0);
  return r * glm::translate(glm::dmat4(1.0), -j[0]);
}

TestHand WebXRHand(const WebXRHandModel& model, const WebXRHandOptions& o) {
  if (model.hand != o.hand) throw std::runtime_error("webxr hand: the model read is the other hand's");
  const glm::dmat4 to_local = glm::scale(glm::dmat4(1.0), dvec3(o.scale)) * WebXRPaperFrame(model.joints_mm, o.hand);
  io::Mesh mesh = model.mesh;
  TransformMesh(mesh, to_local);
  std::array<dvec3, kJointCount> j;
  for (int k = 0; k < kJointCount; ++k) j[k] = dvec3(to_local * glm::dvec4(model.joints_mm[k], 1.0));
  if (o.flex_deg != 0 || o.spread_deg != 0) {
    // Linear blend skinning of the authored (welded) mesh with the file's weights.
    const auto pose = PoseTransforms(j, o.flex_deg, o.spread_deg);
    for (size_t v = 0; v < mesh.vertex_count(); ++v) {
      const glm::dvec4 p(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2], 1.0);
      dvec3 q(0.0);
      for (int c = 0; c < 4; ++c) q += static_cast<double>(model.skin_weights[v][c]) * dvec3(pose[model.skin_joints[v][c]] * p);
      for (int c = 0; c < 3; ++c) mesh.positions[3 * v + c] = static_cast<float>(q[c]);
    }
    for (int k = 1; k < kJointCount; ++k) j[k] = dvec3(pose[kJointParents[k]] * glm::dvec4(j[k], 1.0));
  }
  const bool cut = o.forearm_mm >= 0;
  if (cut) {
    mesh = ClipAtPlane(mesh, dvec3(0, 0, -o.forearm_mm * o.scale), dvec3(0, 0, 1));
    mesh = KeepComponentNear(mesh, j[11]);
  }
  for (int i = 0; i < o.subdivisions; ++i) mesh = synth::LoopSubdivide(mesh);
  if (cut && o.capped) CapBoundaries(mesh);
  // The surface tips along each finger's own distal direction: the tip joints sit ~6 mm inside
  // and 10-13 mm short of the surface tip, and a flexed finger's tip is not its farthest point
  // from the wrist (FindSurfaceTips' peaks), so the skeleton says which way each tip points.
  std::array<dvec3, kFingerCount> tips;
  for (int f = 0; f < kFingerCount; ++f) {
    const int t = FingerTipJoint(static_cast<Finger>(f));
    tips[f] = SurfaceTip(mesh, j[t - 1], j[t], 16.0 * o.scale);
  }
  synth::AddNormalNoise(mesh, o.noise_mm, synth::StreamSeed(o.seed, synth::Stream::Noise));

  TestHand h;
  h.source = "webxr";
  h.hand = o.hand;
  h.capped = !cut || o.capped;
  h.units = o.units;
  h.tip_joints_inside = true;
  const glm::dmat4 to_units = PlaceInScan(mesh, o.paper_frame, o.seed, MillimetresPerUnit(o.units));
  h.mesh = std::move(mesh);
  std::array<dvec3, kJointCount> truth;
  for (int k = 0; k < kJointCount; ++k) truth[k] = dvec3(to_units * glm::dvec4(j[k], 1.0));
  h.joints = truth;
  for (int f = 0; f < kFingerCount; ++f) h.surface_tips[f] = dvec3(to_units * glm::dvec4(tips[f], 1.0));
  h.to_paper_frame = glm::inverse(to_units);
  return h;
}

}  // namespace handrig::testhands
