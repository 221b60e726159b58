// `myoface compile RIG.json -o RIG.myo`: rig source form -> compiled form (with the
// precomputed influence tables), checked by loading the result back.
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "myoface/rigc/rig_file.h"
#include "myoface/rigc/rig_json.h"
#include "myoface/runtime/rig_compiler.h"
#include "output_paths.h"

namespace {

struct Options {
  std::string input;
  std::string output;
  bool quiet = false;
};

int Run(const Options& o) {
  using namespace myoface;
  if (!cli::OutputPathsOk("myoface compile", {{"rig", o.input}}, {{"--output", o.output}}))
    return cli::kExitUsage;
  RigSource source;
  Status st = rigc::LoadRigJson(o.input, &source);
  std::vector<uint8_t> blob;
  if (st.ok()) {
    st = CompileRig(source, &blob);
    if (!st.ok()) st = Status::Error(st.code(), "%s: %s", o.input.c_str(), st.message());
  }
  // Load what was produced, so a compiler bug shows up here and not on the board.
  rigc::LoadedRig loaded;
  if (st.ok()) st = rigc::LoadRigBlob(blob, o.input + " (compiled)", &loaded);
  if (st.ok()) st = rigc::WriteFileBytes(o.output, blob.data(), blob.size());
  if (!st.ok()) {
    std::fprintf(stderr, "myoface compile: %s\n", st.message());
    return cli::kExitError;  // a bad input file is a runtime failure, not a usage error
  }
  if (!o.quiet) {
    const Rig& rig = *loaded.rig();
    // With -o - the blob is on standard output; the summary goes to standard error.
    std::fprintf(o.output == "-" ? stderr : stdout,
                 "%s -> %s: rig \"%s\", %u vertices, %u triangles, %d muscles, %d feature "
                 "points, %d expressions, %u influence entries; %zu bytes, arena %zu bytes\n",
                 o.input.c_str(), o.output.c_str(), rig.name(), rig.num_vertices(),
                 rig.num_triangles(), rig.num_muscles(), rig.num_feature_points(),
                 rig.num_expressions(), rig.num_influence_entries(), blob.size(),
                 rig.arena_bytes());
  }
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("compile",
                         "Compile a rig JSON (source form) into a .myo blob (compiled form with "
                         "the precomputed influence tables)");
  cmd->add_option("rig", opts->input, "Rig JSON file (see docs/model-format.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", opts->output, "Compiled rig to write (.myo)")->required();
  cmd->add_flag("-q,--quiet", opts->quiet, "Print nothing on success");
  cmd->callback([opts, exit_code] { *exit_code = Run(*opts); });
}

}  // namespace

MYOFACE_COMMAND("compile", Setup);
