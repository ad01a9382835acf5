#include "tools/handrig/commands.h"

namespace handrig::cli {

void AddLandmarkOptions(CLI::App& cmd, app::LandmarkOptionNames& names) {
  cmd.add_option("--frame", names.frame, "auto: find the hand's frame; paper: the scan is already in the paper's frame")
      ->check(CLI::IsMember({"auto", "paper"}))
      ->default_val("auto");
  cmd.add_option("--mode", names.mode, "default: robust on real scans; paper: the method exactly as the paper writes it")
      ->check(CLI::IsMember({"default", "paper"}))
      ->default_val("default");
  cmd.add_option("--units", names.units, "units of the scan's coordinates (auto: from the hand's size)")
      ->check(CLI::IsMember({"auto", "mm", "cm", "m"}))
      ->default_val("auto");
  cmd.add_option("--hand", names.hand, "left or right (auto: detected)")
      ->check(CLI::IsMember({"auto", "left", "right"}))
      ->default_val("auto");
}

}  // namespace handrig::cli
