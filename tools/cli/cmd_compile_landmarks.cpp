// `myoface compile-landmarks shape_predictor.dat -o face68.myl`: a dlib-format shape
// predictor into the compact landmark model the detector runs (docs/model-format.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "myoface/platform/input/shape_model_compiler.h"
#include "output_paths.h"

namespace {

struct Options {
  std::string input;
  std::string output;
  int leaf_bits = 8;
  bool quiet = false;
};

int Run(const Options& o) {
  using namespace myoface;
  if (!cli::OutputPathsOk("myoface compile-landmarks", {{"model", o.input}},
                          {{"--output", o.output}}))
    return cli::kExitUsage;
  platform::ShapeModelCompileOptions copt;
  copt.leaf_bits = o.leaf_bits;
  std::vector<uint8_t> bytes;
  platform::ShapeModelCompileReport r;
  Status st = platform::CompileShapeModel(o.input, copt, &bytes, &r);
  if (st.ok()) st = platform::WriteShapeModelFile(o.output, bytes);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface compile-landmarks: %s\n", st.message());
    return st.code() == StatusCode::kInvalidArgument ? cli::kExitUsage : cli::kExitError;
  }
  if (!o.quiet) {
    std::printf(
        "%s -> %s: %d points, %d levels x %d trees of depth %d, %d feature pixels per "
        "level; int%d leaves, largest leaf error %.3g (mean %.3g) of the box size; %zu bytes\n",
        o.input.c_str(), o.output.c_str(), r.points, r.levels, r.trees_per_level, r.tree_depth,
        r.features_per_level, o.leaf_bits, r.max_leaf_error, r.mean_leaf_error, r.bytes);
  }
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "compile-landmarks",
      "Compile a dlib 68-point shape predictor (.dat) into the compact landmark model (.myl)");
  cmd->add_option("model", opts->input,
                  "dlib shape predictor, e.g. "
                  "/usr/share/dlib/shape_predictor_68_face_landmarks.dat")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", opts->output, "Compact model to write (.myl)")->required();
  cmd->add_option("--leaf-bits", opts->leaf_bits, "Leaf quantisation: 8 (int8, default) or 16")
      ->check(CLI::IsMember({8, 16}));
  cmd->add_flag("-q,--quiet", opts->quiet, "Print nothing on success");
  cmd->callback([opts, exit_code] { *exit_code = Run(*opts); });
}

}  // namespace

MYOFACE_COMMAND("compile-landmarks", Setup);
