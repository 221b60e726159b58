#pragma once
// Outputs that would destroy an input: every command checks its output paths before it
// opens any (a truncating open of `run --landmarks a.csv --record a.csv` destroyed the
// input), and that no two outputs are the same file (`--record X --fap X`).
#include <string>
#include <utility>
#include <vector>

#include "myoface/core/status.h"

namespace myoface::cli {

/// An option and the path it names ("--record", "out.csv"); empty paths are ignored.
using NamedPath = std::pair<const char*, std::string>;

/// kInvalidArgument naming both options when an output is the same file as an input
/// (same device and inode) or as another output (the same inode, or the same path once
/// the directories are resolved: a file not created yet). "-" (a standard stream) is
/// never compared.
Status CheckOutputPaths(const std::vector<NamedPath>& inputs,
                        const std::vector<NamedPath>& outputs);

/// CheckOutputPaths, with a failure printed as "<command>: <message>" on stderr; false =
/// the command must stop before it opens anything (exit status 2).
bool OutputPathsOk(const char* command, const std::vector<NamedPath>& inputs,
                   const std::vector<NamedPath>& outputs);

}  // namespace myoface::cli
