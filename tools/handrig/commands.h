// Subcommands of the handrig tool: each file registers one with CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "tools/app/landmark_options.h"

namespace handrig::cli {

// Options every subcommand sees, and the exit code the chosen one sets.
struct Globals {
  std::string device;      // --device: "auto", "cpu", an index or a name substring
  bool validation = false; // --validation: Khronos validation layers on
  int verbosity = 0;       // -v (repeatable) for debug output
  bool quiet = false;      // -q: warnings and errors only
  int exit_code = 0;       // set by the subcommand that ran
};

// --mode, --frame, --units and --hand, as rig and batch both take them.
void AddLandmarkOptions(CLI::App& cmd, app::LandmarkOptionNames& names);

void AddDevicesCommand(CLI::App& app, Globals& globals);
void AddGenerateCommand(CLI::App& app, Globals& globals);
void AddRigCommand(CLI::App& app, Globals& globals);
void AddSimCommand(CLI::App& app, Globals& globals);
void AddCanDecodeCommand(CLI::App& app, Globals& globals);
void AddCanCapacityCommand(CLI::App& app, Globals& globals);
void AddInspectCommand(CLI::App& app, Globals& globals);
void AddConvertCommand(CLI::App& app, Globals& globals);
void AddBatchCommand(CLI::App& app, Globals& globals);
void AddPlayCommand(CLI::App& app, Globals& globals);
void AddServeCommand(CLI::App& app, Globals& globals);

}  // namespace handrig::cli
