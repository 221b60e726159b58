// `myoface import-waters DIR -o waters.json`: the classic Parke–Waters face data
// (faceline.dat, index.dat, muscle.dat, expression-macros.dat) as a rig JSON.
#include <cstdio>
#include <string>

#include "command.h"
#include "myoface/rigc/rig_json.h"
#include "myoface/rigc/waters_import.h"
#include "output_paths.h"

namespace {

struct Options {
  std::string dir;
  std::string output;
  std::string obj;
};

int Run(const Options& o) {
  using namespace myoface;
  if (!cli::OutputPathsOk("myoface import-waters",
                          {{"faceline.dat", o.dir + "/faceline.dat"},
                           {"index.dat", o.dir + "/index.dat"},
                           {"muscle.dat", o.dir + "/muscle.dat"},
                           {"expression-macros.dat", o.dir + "/expression-macros.dat"}},
                          {{"--output", o.output}, {"--obj", o.obj}}))
    return cli::kExitUsage;
  RigSource rig;
  Status st = rigc::ImportWaters(o.dir, &rig);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface import-waters: %s\n", st.message());
    return cli::kExitError;
  }
  st = rigc::WriteRigJson(rig, o.output, rigc::RigJsonMesh{o.obj});
  if (!st.ok()) {
    std::fprintf(stderr, "myoface import-waters: %s\n", st.message());
    return cli::kExitError;
  }
  std::printf(
      "%s -> %s%s%s: %zu vertices, %zu triangles, %zu muscles (geoface), %zu "
      "expressions\n",
      o.dir.c_str(), o.output.c_str(), o.obj.empty() ? "" : " + ", o.obj.c_str(),
      rig.vertices.size(), rig.triangles.size(), rig.muscles.size(), rig.expressions.size());
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "import-waters",
      "Import the Parke-Waters face data (faceline.dat, index.dat, muscle.dat, "
      "expression-macros.dat) as a rig JSON: half face mirrored and welded, quads split, "
      "muscles of kind geoface, the 6 expressions");
  cmd->add_option("dir", opts->dir, "Folder holding the four .dat files")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("-o,--output", opts->output, "Rig JSON to write")->required();
  cmd->add_option("--obj", opts->obj,
                  "Write the mesh to this OBJ file and refer to it from the JSON "
                  "(default: mesh inline in the JSON)")
      ->type_name("FILE");
  cmd->callback([opts, exit_code] { *exit_code = Run(*opts); });
}

}  // namespace

MYOFACE_COMMAND("import-waters", Setup);
