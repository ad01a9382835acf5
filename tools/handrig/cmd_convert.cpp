// `handrig convert IN.glb -o OUT.glb --compression none|draco`: a hand model (or take) written
// again with the other mesh coding, same skeleton, skin, extras and animation. For importers
// without Draco (Debian's Blender ships the glTF add-on but not its Draco library).
// `handrig convert TAKE.glb -o TAKE.bvh`: the take as BVH motion capture.
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/bvh/take_bvh.h"
#include "io/gltf/hand_model_glb.h"
#include "io/gltf/take_glb.h"
#include "io/text/utf8.h"
#include "tools/handrig/commands.h"
#include "core/atomic_file.h"

namespace handrig::cli {
namespace {

struct ConvertOptions {
  std::string input;                  // IN.glb
  std::string output;                 // -o OUT.glb
  std::string compression;            // --compression draco|none (.glb outputs only)
};

std::vector<uint8_t> ReadWhole(const std::string& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) throw io::ModelError(path + ": cannot open: " + std::strerror(errno));
  const std::streamoff size = file.tellg();
  if (size < 0) throw io::ModelError(path + ": cannot read its size");
  if (uint64_t(size) > 0xFFFFFFFFu)
    throw io::ModelError(path + ": " + std::to_string(size) + " bytes is more than a glb can hold (4 GiB)");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  file.seekg(0);
  if (!file.read(reinterpret_cast<char*>(bytes.data()), size)) throw io::ModelError(path + ": read failed");
  return bytes;
}

void RunConvert(const ConvertOptions& o, Globals& globals) {
  const std::vector<uint8_t> in = ReadWhole(o.input);
  io::GlbFileInfo info;
  const io::HandModel model = io::DecodeHandModelGlb(in, o.input, &info);  // throws io::ModelError: exit 1
  const std::optional<io::Take> take = io::DecodeTakeGlb(in, model, o.input);
  if (io::IsBvhPath(o.output)) {
    if (!take) throw io::ModelError(o.input + ": a model without an animation: there is no take to write as BVH");
    io::BvhStats stats;
    std::string text;
    try {
      text = io::EncodeTakeBvh(model, *take, &stats);
    } catch (const io::ModelError& e) {
      throw io::ModelError(o.input + ": " + e.what() + "; nothing written");
    }
    util::WriteFileAtomically(o.output, text);
    spdlog::info("{}: take of {} keys -> {}: BVH, {} frames of {:.4f} s, 25 joints (mm)", io::TerminalSafe(o.input),
                 take->key_count(), io::TerminalSafe(o.output), stats.frames, stats.frame_time_s);
    if (stats.max_time_offset_s > 0.5 * stats.frame_time_s) {
      spdlog::warn("{}: the keys are unevenly spaced (up to {:.3f} s off a fixed frame time); BVH frames are evenly spaced",
                   io::TerminalSafe(o.output), stats.max_time_offset_s);
    }
    globals.exit_code = 0;
    return;
  }
  io::DracoOptions options;
  options.compress = o.compression == "draco";
  // Everything is encoded before the output is touched, and the write is atomic: a failure leaves
  // no file (or the old one).
  const std::vector<uint8_t> out = take ? io::EncodeTakeGlb(model, *take, options) : io::EncodeHandModelGlb(model, options);
  // The output must read back: values at the reader's limits (a joint 10 m from its parent) can
  // round past them when encoded again, and convert never leaves a file handrig refuses.
  try {
    const io::HandModel back = io::DecodeHandModelGlb(out, o.output);
    if (take) (void)io::DecodeTakeGlb(out, back, o.output);
  } catch (const io::ModelError& e) {
    throw io::ModelError(o.input + ": the converted model would not read back, nothing written: " + e.what());
  }
  util::WriteFileAtomically(o.output, out);
  spdlog::info("{}: {} ({} vertices{}) {:.2f} MB -> {}: {} {:.2f} MB", io::TerminalSafe(o.input),
               info.draco ? "Draco" : "plain buffers", model.mesh.vertex_count(),
               take ? ", take of " + std::to_string(take->key_count()) + " keys" : std::string(), in.size() / 1e6,
               io::TerminalSafe(o.output), options.compress ? "Draco" : "plain buffers", out.size() / 1e6);
  globals.exit_code = 0;
}

}  // namespace

void AddConvertCommand(CLI::App& app, Globals& globals) {
  auto opts = std::make_shared<ConvertOptions>();
  auto* cmd = app.add_subcommand("convert", "write a hand model or take (.glb) again, Draco-compressed or with plain glTF buffers, or a take as BVH");
  cmd->add_option("input", opts->input, "the model or take (.glb from rig, batch or play --record)")->required();
  cmd->add_option("-o,--output", opts->output,
                  "the converted file, written atomically: .glb, or .bvh (a take's motion as BVH)")->required();
  cmd->add_option("--compression", opts->compression,
                  "draco: KHR_draco_mesh_compression; none: plain glTF buffers (importers without Draco); .glb only")
      ->check(CLI::IsMember({"draco", "none"}));
  cmd->callback([opts, &globals] {
    // Usage errors (exit status 2) before any file is read.
    if (io::IsBvhPath(opts->output) && !opts->compression.empty()) {
      throw CLI::ValidationError("--compression", "a .bvh output has no mesh to compress");
    }
    if (!io::IsBvhPath(opts->output) && opts->compression.empty()) {
      throw CLI::ValidationError("--compression", "a .glb output needs --compression draco|none");
    }
    RunConvert(*opts, globals);
  });
}

}  // namespace handrig::cli
