#pragma once
// The `--rig FILE` option shared by every subcommand that works on a rig: a rig JSON
// (compiled in memory), a compiled .myo, or — when the option is absent — the default
// rig compiled into the executable (runtime/default_rig).
#include <string>

#include <CLI/CLI.hpp>

#include "myoface/core/status.h"
#include "myoface/rigc/rig_file.h"

namespace myoface::cli {

/// Adds `--rig FILE` to `cmd`; the path (empty when not given) is stored in `*path`.
CLI::Option* AddRigOption(CLI::App* cmd, std::string* path);

/// Loads the rig named by `path`, or the built-in default rig when `path` is empty.
Status LoadCommandRig(const std::string& path, rigc::LoadedRig* out);

}  // namespace myoface::cli
