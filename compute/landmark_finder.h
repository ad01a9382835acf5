// Scan -> landmarks: the paper's method (Hand norm, Hand boundary, tips and roots, Finger
// boundary, Finger norm, joints) as a pipeline of jobs that run on the GPU (or their CPU
// references), plus what the paper leaves open: units, alignment, handedness, the forearm, finger
// segmentation and joint centres. See docs/method.md for every decision.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "compute/hand_norm.h"
#include "core/landmarks.h"
#include "compute/profile.h"
#include "engine/context.h"

namespace handrig {

// The mesh is not a hand handrig can rig; the message says what was found instead.
class HandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class LandmarkMode {
  Default,  // robust: forearm removed, polar Hand boundary, webs on the surface, finger-plane profiles
  Paper,    // as written: (x, Hand norm) boundary, vertex-count outer roots, yz-plane finger profiles
};

enum class FrameChoice {
  Auto,   // find the paper frame (PCA + anatomical sign rules)
  Paper,  // the input is already in the paper frame (x across fingers, y thickness, z towards the tips)
};

struct LandmarkOptions {
  LandmarkMode mode = LandmarkMode::Default;   // which method
  FrameChoice frame = FrameChoice::Auto;       // alignment
  std::optional<Units> units;                  // input units; empty: detected from the hand's size
  std::optional<Handedness> hand;              // empty: detected
  unsigned threads = 0;                        // CPU threads (0: all)
  uint32_t max_chunk_vertices = 0;             // cap on vertices per GPU binding (tests)
  bool profiles_on_cpu_device = false;         // run the profile shader on a CPU Vulkan device too (tests); else its CPU reference there
};

// One finger's profile: the Finger boundary (dorsal/palmar silhouettes) along its axis.
struct FingerProfile {
  ProfileAxis axis;                  // s axis (paper frame, s = 0 at the roots' midpoint)
  uint32_t bins = 0;                 // bins along s
  std::vector<float> t_max, t_min;   // dorsal / palmar silhouette per bin (paper frame mm, relative to the line)
  std::vector<float> w_max, w_min;   // lateral extent per bin
  std::vector<uint32_t> count;       // member vertices per bin
  std::array<float, 4> joint_s{};    // s of the found joints, proximal first (MCP/PIP/DIP, thumb CMC/MCP/IP) and tip
  std::array<bool, 3> from_profile{};  // whether each joint came from a profile extremum (else the anatomical prior)
  double mcp_from_webs = 0;          // the webs' share in a finger MCP's position along the finger (0: the phalanx ratio alone)
  double mcp_sd = 0.17;              // one standard deviation of the finger MCP's position, in proximal phalanx lengths
};

struct LandmarkDiagnostics {
  glm::dmat4 to_frame{1.0};          // input -> paper frame (mm)
  double mm_per_unit = 1.0;          // input unit size
  glm::dvec3 origin{0.0};            // Hand-norm origin, paper frame
  double wrist_z = 0.0;              // forearm cut-off plane, paper frame z
  EnvelopeKey key = EnvelopeKey::X;  // Hand boundary key (x or angle)
  float key_min = 0, key_max = 0;    // its range
  std::vector<float> envelope;       // Hand boundary: max Hand norm per bin (-1 empty)
  std::vector<uint32_t> envelope_vertex;  // the vertex per bin
  std::array<uint32_t, 5> tip_vertex{};   // mesh vertices of the tips (thumb..little)
  std::array<std::array<uint32_t, 2>, 5> root_vertex{};  // and the roots
  std::array<FingerProfile, 5> fingers;  // Finger boundaries
  std::vector<std::pair<std::string, double>> timings_ms;  // per stage (wall clock, host)
  std::vector<std::pair<std::string, double>> device_ms;   // per GPU pass (device timestamps)
  std::vector<std::string> notes;    // decisions worth telling the user (fallbacks, uncertainties)
  bool wrist_from_proportions = false;     // the wrist came from the hand's proportions, not the knee of its cross-section
  std::array<double, kJointCount> uncertainty_mm{};  // per joint: one standard deviation its source allows (docs/method.md)
  std::string device;                // Vulkan device name, or "cpu"
};

struct LandmarkResult {
  HandLandmarks landmarks;           // in the input's coordinates and units
  LandmarkDiagnostics diagnostics;   // what the figures and the report show
};

class LandmarkFinder {
 public:
  // ctx == nullptr runs the CPU references of every pass.
  explicit LandmarkFinder(engine::Context* ctx);
  ~LandmarkFinder();
  LandmarkFinder(const LandmarkFinder&) = delete;
  LandmarkFinder& operator=(const LandmarkFinder&) = delete;

  // positions: xyz per vertex; indices: triangles (used for the webs and segmentation).
  // Throws HandError when the mesh is not a single hand.
  LandmarkResult Find(std::span<const float> positions, std::span<const uint32_t> indices,
                      const LandmarkOptions& options);

 private:
  // Find on a mesh that is the hand alone (Find has set the other pieces aside).
  LandmarkResult FindOnHand(std::span<const float> positions, std::span<const uint32_t> indices,
                            const LandmarkOptions& options);
  struct Passes;
  engine::Context* ctx_;
  Passes* passes_ = nullptr;
};

}  // namespace handrig
