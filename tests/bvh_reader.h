// A small BVH reader for the tests, written from the format's description and not from
// handrig's writer: the hierarchy (any channels, in any order), the frames, and forward
// kinematics to joint positions. Throws std::runtime_error on anything malformed.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace handrig::test {

struct BvhJoint {
  std::string name;
  int parent = -1;
  glm::dvec3 offset{0.0};
  std::vector<std::string> channels;  // e.g. Xposition, Zrotation
  size_t first_channel = 0;           // index into a frame's values
  bool has_end_site = false;
  glm::dvec3 end_site{0.0};
};

struct Bvh {
  std::vector<BvhJoint> joints;  // in file order (parents first)
  size_t channel_count = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> frames;  // channel_count values each

  int Find(const std::string& name) const {
    for (size_t i = 0; i < joints.size(); ++i) {
      if (joints[i].name == name) return int(i);
    }
    return -1;
  }

  // World position of every joint at a frame: world = parent * T(offset) * (channels in order),
  // a position channel translating, a rotation channel rotating about its axis (degrees).
  std::vector<glm::dvec3> Positions(size_t frame) const {
    std::vector<glm::dmat4> world(joints.size());
    std::vector<glm::dvec3> out(joints.size());
    const std::vector<double>& v = frames.at(frame);
    for (size_t j = 0; j < joints.size(); ++j) {
      const BvhJoint& b = joints[j];
      glm::dmat4 local = glm::translate(glm::dmat4(1.0), b.offset);
      for (size_t c = 0; c < b.channels.size(); ++c) {
        const double x = v[b.first_channel + c];
        const std::string& ch = b.channels[c];
        const int axis = ch[0] == 'X' ? 0 : ch[0] == 'Y' ? 1 : 2;
        glm::dvec3 unit(0.0);
        unit[axis] = 1.0;
        if (ch.substr(1) == "position") {
          local = glm::translate(local, unit * x);
        } else {
          local = glm::rotate(local, x * M_PI / 180.0, unit);
        }
      }
      world[j] = b.parent < 0 ? local : world[b.parent] * local;
      out[j] = glm::dvec3(world[j][3]);
    }
    return out;
  }
};

inline Bvh ParseBvh(const std::string& text) {
  std::istringstream in(text);
  auto next = [&]() {
    std::string t;
    if (!(in >> t)) throw std::runtime_error("BVH: unexpected end of file");
    return t;
  };
  auto expect = [&](const std::string& want) {
    const std::string t = next();
    if (t != want) throw std::runtime_error("BVH: expected '" + want + "', got '" + t + "'");
  };
  auto number = [&]() {
    const std::string t = next();
    size_t used = 0;
    const double d = std::stod(t, &used);
    if (used != t.size() || !std::isfinite(d)) throw std::runtime_error("BVH: not a number: '" + t + "'");
    return d;
  };
  Bvh bvh;
  expect("HIERARCHY");
  std::vector<int> stack;
  std::string t = next();
  if (t != "ROOT") throw std::runtime_error("BVH: expected ROOT, got '" + t + "'");
  while (true) {
    if (t == "ROOT" || t == "JOINT") {
      BvhJoint j;
      j.name = next();
      j.parent = stack.empty() ? -1 : stack.back();
      expect("{");
      expect("OFFSET");
      j.offset = {number(), number(), number()};
      expect("CHANNELS");
      const int n = int(number());
      for (int c = 0; c < n; ++c) j.channels.push_back(next());
      j.first_channel = bvh.channel_count;
      bvh.channel_count += n;
      stack.push_back(int(bvh.joints.size()));
      bvh.joints.push_back(j);
    } else if (t == "End") {
      expect("Site");
      expect("{");
      expect("OFFSET");
      BvhJoint& owner = bvh.joints.at(stack.back());
      owner.has_end_site = true;
      owner.end_site = {number(), number(), number()};
      expect("}");
    } else if (t == "}") {
      if (stack.empty()) throw std::runtime_error("BVH: unbalanced '}'");
      stack.pop_back();
    } else if (t == "MOTION") {
      break;
    } else {
      throw std::runtime_error("BVH: unexpected '" + t + "' in the hierarchy");
    }
    t = next();
  }
  if (!stack.empty()) throw std::runtime_error("BVH: hierarchy not closed before MOTION");
  expect("Frames:");
  const size_t frames = size_t(number());
  expect("Frame");
  expect("Time:");
  bvh.frame_time = number();
  for (size_t f = 0; f < frames; ++f) {
    std::vector<double> v(bvh.channel_count);
    for (double& x : v) x = number();
    bvh.frames.push_back(std::move(v));
  }
  std::string rest;
  if (in >> rest) throw std::runtime_error("BVH: more values than Frames x channels");
  return bvh;
}

}  // namespace handrig::test
