// `handrig play`: the personal model animated from live sensor samples, skinned on the GPU per
// sample (newest sample wins), with latency statistics, PNG frames and the solved poses.
// The options; the work is tools/app/play.cpp.
#include "io/bvh/take_bvh.h"
#include "tools/app/play.h"
#include "tools/handrig/commands.h"

namespace handrig::cli {

void AddPlayCommand(CLI::App& app, Globals& globals) {
  auto args = std::make_shared<app::PlayRequest>();
  auto* cmd = app.add_subcommand("play", "animate the personal model from live sensor samples (GPU skinning)");
  cmd->add_option("--model", args->model, "the personal model (.glb from `handrig rig -o`)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--source", args->source, "SOURCE: candump log file (replayed in real time), udp:HOST:PORT or can:IFACE")
      ->required();
  cmd->add_option("--layout", args->layout, "sensor layout: default (16), wrist-and-tips (6) or a JSON file")
      ->capture_default_str();
  cmd->add_option("--skinning", args->skinning, "lbs (linear blend) or dqs (dual quaternion)")->capture_default_str();
  auto* record = cmd->add_option("--record", args->record,
                                 "write the take: the model with a glTF animation of the skinned samples (.glb), "
                                 "or the skeleton's motion as BVH (.bvh: one frame per skinned sample)");
  auto* compression = cmd->add_option("--compression", args->compression, "the take's mesh: draco or none (plain glTF buffers; see rig)")
      ->check(CLI::IsMember({"draco", "none"}))
      ->default_val("draco")
      ->needs(record);
  cmd->add_option("--render", args->render, "write rendered frames into DIR (PNG)");
  cmd->add_option("--render-size", args->render_size, "rendered frame width and height in pixels")->capture_default_str();
  cmd->add_option("--render-every", args->render_every, "render every Nth skinned sample")->capture_default_str();
  cmd->add_option("--stats", args->stats, "write samples, skips, dropouts and latency statistics (JSON)");
  cmd->add_option("--poses", args->poses, "write each skinned sample's solved joint rotations (JSON lines)");
  cmd->add_flag("--calibrate", args->calibrate,
                "take the first complete sample as the reference pose (the scan pose): it fixes each sensor's "
                "offset from its bone");
  cmd->add_option("--duration", args->duration, "stop a live source after this many seconds (0: until Ctrl-C)");
  cmd->callback([args, compression, &globals] {
    if (compression->count() > 0 && io::IsBvhPath(args->record)) {
      throw CLI::ValidationError("--compression", "a .bvh take has no mesh to compress");
    }
    app::Play(*args, {globals.device, globals.validation});
    globals.exit_code = 0;
  });
}


}  // namespace handrig::cli
