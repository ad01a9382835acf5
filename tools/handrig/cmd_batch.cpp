// `handrig batch INPUT -o OUT_DIR`: every scan of a folder or manifest becomes a model, a report
// and its figures, pipelined, resumable and sharded (docs/batch.md). The options; the work is
// tools/app/batch.cpp.
#include "tools/app/batch.h"
#include "tools/handrig/commands.h"

namespace handrig::cli {

void AddBatchCommand(CLI::App& app, Globals& globals) {
  auto o = std::make_shared<app::BatchRequest>();
  auto* cmd = app.add_subcommand("batch", "rig every scan of a folder or manifest: models, reports, figures, a summary");
  cmd->add_option("input", o->input, "folder of scans (searched recursively) or a manifest (one path per line)");
  cmd->add_option("-o,--output", o->out, "output folder: NAME.glb, NAME.json, NAME.figures/, summary.json/.csv")->required();
  cmd->add_option("--jobs", o->jobs,
                  "threads that encode and write models while the device works on the next scan (0: one per core)")
      ->check(CLI::Range(0u, 64u))
      ->default_val(0);
  cmd->add_option("--shard", o->shard, "process only share I of N (0 <= I < N), for job arrays; then --merge")
      ->default_val("0/1");
  cmd->add_flag("--merge", o->merge, "combine the shard summaries in OUT_DIR into summary.json/.csv");
  cmd->add_flag("--sequential", o->sequential, "no pipelining: each scan's stages one after another");
  cmd->add_flag("--force", o->force, "redo scans whose outputs are up to date");
  cmd->add_flag("!--no-figures", o->figures, "do not draw the figures");
  cmd->add_option("--skeleton", o->skeleton, "nested or webxr (see rig)")
      ->check(CLI::IsMember({"nested", "webxr"}))
      ->default_val("nested");
  cmd->add_option("--target-vertices", o->target_vertices, "also write NAME.playback.glb of about N vertices")
      ->check(CLI::Range(size_t(1000), size_t(100000000)));
  AddLandmarkOptions(*cmd, o->landmarks);
  cmd->add_option("--weights", o->weights, "auto, gpu or cpu (see rig)")
      ->check(CLI::IsMember({"auto", "gpu", "cpu"}))
      ->default_val("auto");
  cmd->add_option("--compression", o->compression, "draco or none (see rig)")
      ->check(CLI::IsMember({"draco", "none"}))
      ->default_val("draco");
  cmd->add_option("--keypoints", o->keypoints, "webxr, openxr or 21: the joints also in that convention (see rig)")
      ->check(CLI::IsMember({"webxr", "openxr", "21"}))
      ->default_val("webxr");
  cmd->callback([o, &globals] { globals.exit_code = app::Batch(*o, {globals.device, globals.validation}, globals.quiet); });
}


}  // namespace handrig::cli
