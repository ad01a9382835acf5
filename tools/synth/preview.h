// A quick visual check of a generated scan: shaded orthographic views (dorsal, palmar, radial
// side, and the middle finger alone from the side, enlarged) with the truth marked, as a PNG.
// Faces seen from behind are drawn red, so a winding error shows at a glance.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "core/landmarks.h"
#include "core/mesh.h"

namespace handrig::synth {

// to_paper maps the mesh and truth coordinates to the paper frame (mm); truth may be null.
void RenderPreviewPng(const std::string& path, const io::Mesh& mesh, const HandLandmarks* truth,
                      const glm::dmat4& to_paper, int panel_px = 640);

}  // namespace handrig::synth
