#pragma once
// Subcommand registry for the `myoface` executable. Each subcommand lives in its own
// tools/cli/cmd_<name>.cpp and registers itself with a static MYOFACE_COMMAND(...) object;
// the files are compiled straight into the executable (not a static library), so no
// registrar is dropped by the linker and main.cpp never needs editing.
#include <functional>
#include <vector>

#include <CLI/CLI.hpp>

namespace myoface::cli {

/// Adds one subcommand to `app` (options + callback). The callback's return value is
/// the process exit code, stored through `exit_code`.
using CommandSetup = void (*)(CLI::App& app, int* exit_code);

/// Registers a subcommand setup function; returns true (for static initialisation).
bool RegisterCommand(const char* name, CommandSetup setup);

/// All registered commands, sorted by name.
std::vector<std::pair<const char*, CommandSetup>>& Commands();

/// Documented exit codes of every subcommand.
enum ExitCode : int {
  kExitOk = 0,
  kExitError = 1,         ///< Runtime failure (I/O, corrupt file, device error).
  kExitUsage = 2,         ///< Bad command line or configuration; nothing ran.
  kExitInterrupted = 130  ///< Stopped by SIGINT after a clean shutdown (128 + 2); `run` returns
                          ///< 128 + the signal for each stop signal (run_signals.h).
};

}  // namespace myoface::cli

#define MYOFACE_CONCAT_(a, b) a##b
#define MYOFACE_CONCAT(a, b) MYOFACE_CONCAT_(a, b)
/// MYOFACE_COMMAND("name", SetupFunction);
#define MYOFACE_COMMAND(name, fn)                            \
  static const bool MYOFACE_CONCAT(kRegistered_, __LINE__) = \
      ::myoface::cli::RegisterCommand(name, fn)
