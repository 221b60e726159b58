// The `myoface` command line: one executable, one subcommand per file (see command.h).
#include <algorithm>
#include <cstring>

#include "command.h"

namespace myoface::cli {

std::vector<std::pair<const char*, CommandSetup>>& Commands() {
  static std::vector<std::pair<const char*, CommandSetup>> commands;
  return commands;
}

bool RegisterCommand(const char* name, CommandSetup setup) {
  Commands().emplace_back(name, setup);
  return true;
}

}  // namespace myoface::cli

int main(int argc, char** argv) {
  using namespace myoface::cli;
  CLI::App app{"myoface: camera to face parameters (Waters muscle contractions, head pose, "
               "expressions) for single-board computers"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("myoface ") + MYOFACE_VERSION);
  int exit_code = kExitOk;
  auto& cmds = Commands();
  std::sort(cmds.begin(), cmds.end(),
            [](const auto& a, const auto& b) { return std::strcmp(a.first, b.first) < 0; });
  for (auto& [name, setup] : cmds) setup(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  return exit_code;
}
