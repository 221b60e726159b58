// `myoface version`: prints the version and which optional components are built in.
#include <cstdio>

#include "command.h"

namespace {

void Setup(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("version", "Print the version and the built-in components");
  cmd->callback([exit_code] {
    std::printf("myoface %s\n", MYOFACE_VERSION);
    *exit_code = myoface::cli::kExitOk;
  });
}

}  // namespace

MYOFACE_COMMAND("version", Setup);
