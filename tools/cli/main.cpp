// The `myoface` command line: one executable, one subcommand per file (see command.h).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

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

namespace {

// "a, b, c" of the --options `app` accepts, those of its option groups (CLI11 keeps them
// as unnamed subcommands) included.
std::string OptionNames(const CLI::App& app) {
  std::string names;
  auto add = [&names](const CLI::App& from) {
    for (const CLI::Option* opt : from.get_options()) {
      const std::string name = opt->get_name();
      if (name.empty() || name[0] != '-') continue;  // positional arguments
      names += (names.empty() ? "" : ", ") + name;
    }
  };
  add(app);
  for (const CLI::App* group :
       app.get_subcommands([](const CLI::App* sub) { return sub->get_name().empty(); })) {
    add(*group);
  }
  return names;
}

std::string CommandNames() {
  std::string names;
  for (const auto& [name, setup] : myoface::cli::Commands()) {
    names += (names.empty() ? "" : ", ") + std::string(name);
  }
  return names;
}

// `myoface bogus` and `myoface run --bogus`: say what was given and what exists (CLI11
// alone says "A subcommand is required" / "The following argument was not expected").
int UnknownCommand(const char* given) {
  std::fprintf(stderr,
               "myoface: unknown command '%s'\n  commands: %s\n  (myoface --help describes them)\n",
               given, CommandNames().c_str());
  return myoface::cli::kExitUsage;
}

int UnknownArguments(const CLI::App& app) {
  const std::vector<CLI::App*> parsed = app.get_subcommands();
  const CLI::App& where = parsed.empty() ? app : *parsed.back();
  const std::string path = parsed.empty() ? "myoface" : "myoface " + where.get_name();
  std::string given;
  for (const std::string& arg : where.remaining())
    given += (given.empty() ? "'" : " '") + arg + "'";
  std::fprintf(stderr,
               "%s: unknown option or argument %s\n  options: %s\n  (%s --help describes them)\n",
               path.c_str(), given.c_str(), OptionNames(where).c_str(), path.c_str());
  return myoface::cli::kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace myoface::cli;
  // Named, so usage lines and man pages say "myoface", not the path it was started by.
  CLI::App app{
      "myoface: camera to face parameters (Waters muscle contractions, head pose, "
      "expressions) for single-board computers",
      "myoface"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("myoface ") + MYOFACE_VERSION);
  int exit_code = kExitOk;
  auto& cmds = Commands();
  std::sort(cmds.begin(), cmds.end(),
            [](const auto& a, const auto& b) { return std::strcmp(a.first, b.first) < 0; });
  for (auto& [name, setup] : cmds) setup(app, &exit_code);
  // The first argument that is not an option must be a command.
  if (argc > 1 && argv[1][0] != '-' && std::none_of(cmds.begin(), cmds.end(), [&](const auto& c) {
        return std::strcmp(c.first, argv[1]) == 0;
      })) {
    return UnknownCommand(argv[1]);
  }
  // No exception leaves main: CLI11 reports parse errors as exceptions (usage, exit 2);
  // anything else escaping a subcommand (std::bad_alloc, a library's throw we did not
  // map to a Status) is a runtime failure with its message, exit 1, never std::terminate.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ExtrasError&) {
    return UnknownArguments(app);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "myoface: out of memory\n");
    return kExitError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "myoface: %s\n", e.what());
    return kExitError;
  } catch (...) {
    std::fprintf(stderr, "myoface: unexpected error\n");
    return kExitError;
  }
  return exit_code;
}
