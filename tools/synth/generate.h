// The synthetic hand scan generator: a hand (or a bad-input shape) meshed from its distance
// field, with scanner noise, placed and scaled as asked, and its exact ground truth.
#pragma once

#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/landmarks.h"
#include "core/mesh.h"
#include "tools/synth/hand_params.h"
#include "tools/synth/hand_sdf.h"
#include "tools/synth/skeleton.h"

namespace handrig::synth {

struct GenerationTimings {
  double shape_ms = 0.0;   // skeleton, breadth calibration and distance field
  double mesh_ms = 0.0;    // spacing pilot and marching cubes
  double noise_ms = 0.0;   // scanner noise
  double truth_ms = 0.0;   // web and root search, measurements
  double total_ms = 0.0;
};

struct GeneratedHand {
  io::Mesh mesh;                          // the scan, in output coordinates and units
  std::optional<HandLandmarks> truth;     // ground truth in the same coordinates and units; empty for sphere / two-hands
  glm::dmat4 paper_to_output{1.0};        // canonical paper frame (mm) -> output coordinates (undoes truth->to_paper_frame)
  double grid_spacing_mm = 0.0;           // marching cubes cell size
  double cut_z_mm = 0.0;                  // the forearm cut plane, z in the paper frame (no cut for a sphere)
  HandSkeleton skeleton;                  // the canonical right-hand skeleton of the (first) hand
  GenerationTimings timings;
  std::string generator_json;             // a JSON object: parameters and derived values, for the report's "generator"
};

// A hand's skeleton and distance field in the canonical frame (right hand, mm), with the
// lateral scale solved so that the surface breadth matches params (what GenerateHand meshes).
struct HandShape {
  HandSkeleton skeleton;
  HandSdf field;
  WebPads pads;  // the interdigital pads' reaches (solved for --web)
};
HandShape BuildHandShape(const HandParams& params);

// How far inside the surface the truth's roots are found: 0, but for touching fingers (whose
// webs are where the slot between them opens once the contact overlap is taken off; where a
// slot is too narrow for that, GenerateHand takes two, three or four times it and says so in
// the generator JSON's root_inset_mm).
double RootInsetMm(const HandParams& params, const HandSkeleton& skeleton);

// Canonical paper frame (mm, already mirrored for a left hand) -> output coordinates.
glm::dmat4 PaperToOutput(const HandParams& params);

// Throws ParamError for bad parameters, std::runtime_error if generation fails.
GeneratedHand GenerateHand(const HandParams& params);

}  // namespace handrig::synth
