// `myoface export-gltf [--rig R] -o face.glb`: the rig (the built-in default rig unless
// --rig) as glTF 2.0 with normals, a PBR material and morph targets named by muscle,
// weight 1 = the muscle's far bound (see tools/render/include/myoface/render/gltf_export.h
// for the rotations' power targets and the extras).
#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "myoface/render/gltf_export.h"
#include "output_paths.h"
#include "rig_loading.h"

namespace {

struct Options {
  std::string rig, output;
};

int Run(const Options& o) {
  using namespace myoface;
  if (!cli::OutputPathsOk("export-gltf", {{"--rig", o.rig}}, {{"--output", o.output}}))
    return cli::kExitUsage;
  rigc::LoadedRig loaded;
  Status st = cli::LoadCommandRig(o.rig, &loaded);
  if (!st.ok()) {
    std::fprintf(stderr, "export-gltf: %s\n", st.message());
    return cli::kExitUsage;
  }
  const bool binary = !(o.output.size() >= 5 && o.output.substr(o.output.size() - 5) == ".gltf");
  st = render::ExportGltf(*loaded.rig(), o.output, binary);
  if (!st.ok()) {
    std::fprintf(stderr, "export-gltf: %s\n", st.message());
    return cli::kExitError;
  }
  std::printf("wrote %s (%s): %u vertices, %d muscles as morph targets (weight 1 = far bound)\n",
              o.output.c_str(), binary ? "glb" : "gltf", loaded.rig()->num_vertices(),
              loaded.rig()->num_muscles());
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "export-gltf", "Export a rig as glTF 2.0: normals, material, morph targets per muscle");
  myoface::cli::AddRigOption(cmd, &o->rig);
  cmd->add_option("-o,--output", o->output, "Output .glb (binary) or .gltf (JSON)")->required();
  cmd->callback([o, exit_code] { *exit_code = Run(*o); });
}

}  // namespace

MYOFACE_COMMAND("export-gltf", Setup);
