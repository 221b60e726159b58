// `myoface generate-rig -o DIR`: writes the default face rig (face.obj + rig.json) made by
// the procedural generator in tools/riggen. The committed models/default is its output.
#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "myoface/riggen/default_face.h"

namespace {

void Setup(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "generate-rig", "Generate the default face rig (face.obj + rig.json) into a folder");
  auto dir = std::make_shared<std::string>("models/default");
  cmd->add_option("-o,--output", *dir, "Output folder (created if missing)")->capture_default_str();
  cmd->callback([exit_code, dir] {
    const myoface::Status st = myoface::riggen::WriteDefaultFace({}, *dir);
    if (!st.ok()) {
      std::fprintf(stderr, "generate-rig: %s\n", st.message());
      *exit_code = myoface::cli::kExitError;
      return;
    }
    std::printf("wrote %s/face.obj and %s/rig.json\n", dir->c_str(), dir->c_str());
    *exit_code = myoface::cli::kExitOk;
  });
}

}  // namespace

MYOFACE_COMMAND("generate-rig", Setup);
