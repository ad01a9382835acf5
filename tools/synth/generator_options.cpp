#include "tools/synth/generator_options.h"

namespace handrig::synth {

HandParams GeneratorOptions::ToParams() const {
  HandParams p = params;
  p.shape = ParseShape(shape);
  p.hand = ParseHandedness(hand);
  p.units = ParseUnits(units);
  ParseOrientation(orientation, p);
  if (const JobCheck c = p.Validate(); !c) throw ParamError(c.why);
  return p;
}

void AddGeneratorOptions(CLI::App& app, GeneratorOptions& o) {
  HandParams& p = o.params;
  app.add_option("--shape", o.shape, "hand, sphere (no hand: bad input) or two-hands (bad input)")->capture_default_str();
  app.add_option("--hand", o.hand, "right or left (a left hand is the exact mirror image)")->capture_default_str();
  app.add_option("--length", p.length_mm, "hand length, wrist joint to middle fingertip, fingers straight (mm, 120-260)")
      ->capture_default_str();
  app.add_option("--breadth", p.breadth_mm, "surface breadth across the MCP heads (mm, 0.40-0.52 x length); 0 = 0.46 x length")
      ->capture_default_str();
  app.add_option("--spread", p.spread_deg, "index-middle abduction at the MCP (deg, 0-20); the others follow")
      ->capture_default_str();
  app.add_option("--flexion", p.flexion_deg, "flexion of MCP/PIP/DIP towards palmar (deg, 0-25)")->capture_default_str();
  app.add_option("--noise", p.noise_mm, "scanner noise: sigma of the displacement along the normal (mm, 0-1)")
      ->capture_default_str();
  app.add_option("--vertices", p.target_vertices, "target vertex count (10000-5000000, lands within 15 %)")
      ->capture_default_str();
  app.add_option("--forearm", p.forearm_mm, "forearm kept beyond the wrist joint before the cut (mm, 0-150)")
      ->capture_default_str();
  app.add_flag("--capped", p.capped, "close the cut with a flat cap (a watertight scan, as scanners' fusion output)");
  app.add_flag("--smooth", p.smooth, "no creases, knuckle bulges or nails (as artist-made or smoothed scans)");
  app.add_option("--bone-variation", p.bone_variation_pct,
                 "every bone's length drawn independently within +-PCT % of its published mean (0-20; the truth follows)")
      ->capture_default_str();
  app.add_option("--web", p.web_fraction,
                 "web margins (index-middle, middle-ring, ring-little) this fraction of the proximal phalanx distal of "
                 "the MCPs (0.33-0.5: a third to a half lies inside the palm); 0 = the default palm pads (about 0.4)")
      ->capture_default_str();
  app.add_option("--thumb-adduction", p.thumb_adduction,
                 "0 = thumb abducted (relaxed), 1 = adducted along the radial side of the palm, between: blended")
      ->capture_default_str();
  app.add_flag("--touching", p.touching, "adjacent fingers in contact at the PIPs (replaces the fingers' --spread)");
  app.add_option("--low-poly", p.low_poly_vertices,
                 "0, or mesh with this many vertices (500-20000), Loop-subdivide up to --vertices and put the "
                 "vertices back on the surface: a non-uniform vertex density, as artist meshes")
      ->capture_default_str();
  app.add_option("--orientation", o.orientation,
                 "paper (canonical frame), random (rotation + translation up to 500 mm from the seed) or RX,RY,RZ "
                 "(degrees about x, then y, then z)")
      ->capture_default_str();
  app.add_option("--units", o.units, "units of the output coordinates: mm, cm or m")->capture_default_str();
  app.add_option("--seed", p.seed, "seed of the pose variation, the noise and the random orientation")
      ->capture_default_str();
  app.add_option("--threads", p.threads, "worker threads (the output does not depend on it)")->capture_default_str();
}

}  // namespace handrig::synth
