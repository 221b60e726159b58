// `myoface render [--rig R] [--expression NAME] [--contractions name=value,...]
//  [--yaw DEG] [--pitch DEG] [--gaze-yaw DEG] [--gaze-pitch DEG] [--wireframe] [--muscles]
//  [--landmarks] [--size PX]
//  [--contact-sheet [--expressions a,b,...]] -o out.png`: draws a rig (the built-in
// default rig unless --rig) with the software rasteriser in tools/render.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "contraction_args.h"
#include "myoface/render/rig_render.h"
#include "output_paths.h"
#include "rig_loading.h"

namespace {

struct Options {
  std::string rig, expression, contractions, output, expressions;
  double yaw = 0, pitch = 0;
  double gaze_yaw = 0, gaze_pitch = 0;
  int size = 512;
  bool wireframe = false, muscles = false, landmarks = false, sheet = false;
};

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  size_t pos = 0;
  while (pos <= s.size()) {
    size_t comma = s.find(',', pos);
    if (comma == std::string::npos) comma = s.size();
    if (comma > pos) out.push_back(s.substr(pos, comma - pos));
    pos = comma + 1;
  }
  return out;
}

int Run(const Options& o) {
  using namespace myoface;
  if (!cli::OutputPathsOk("render", {{"--rig", o.rig}}, {{"--output", o.output}}))
    return cli::kExitUsage;
  rigc::LoadedRig loaded;
  Status st = cli::LoadCommandRig(o.rig, &loaded);
  if (!st.ok()) {
    std::fprintf(stderr, "render: %s\n", st.message());
    return cli::kExitUsage;
  }
  const Rig& rig = *loaded.rig();
  render::RigRenderOptions ro;
  ro.width = ro.height = o.size;
  ro.yaw_deg = o.yaw;
  ro.pitch_deg = o.pitch;
  ro.gaze_yaw_deg = o.gaze_yaw;
  ro.gaze_pitch_deg = o.gaze_pitch;
  ro.wireframe = o.wireframe;
  ro.muscles = o.muscles;
  ro.feature_points = o.landmarks;
  render::RgbImage image;
  if (o.sheet) {
    std::vector<std::string> names = SplitCommas(o.expressions);
    if (names.empty()) {
      for (int e = 0; e < rig.num_expressions(); ++e) names.push_back(rig.expression(e).name);
    }
    if (names.empty()) {
      std::fprintf(stderr, "render: rig \"%s\" has no expressions for a contact sheet\n",
                   rig.name());
      return cli::kExitUsage;
    }
    const int columns = names.size() > 4 ? static_cast<int>(std::ceil(std::sqrt(names.size())))
                                         : static_cast<int>(names.size());
    st = render::RenderContactSheet(rig, names, columns, o.size, ro, &image);
  } else {
    std::vector<float> c;
    std::string error;
    if (!cli::PoseContractions(rig, o.expression, o.contractions, &c, &error)) {
      std::fprintf(stderr, "render: %s\n", error.c_str());
      return cli::kExitUsage;
    }
    st = render::RenderRig(rig, c.data(), ro, &image);
  }
  if (st.ok()) st = render::WritePng(image, o.output);
  if (!st.ok()) {
    std::fprintf(stderr, "render: %s\n", st.message());
    return cli::kExitError;
  }
  // With -o - the PNG is on standard output; what was written is said on standard error.
  std::fprintf(o.output == "-" ? stderr : stdout, "wrote %s (%dx%d) of rig \"%s\" (%s)\n",
               o.output == "-" ? "standard output" : o.output.c_str(), image.width, image.height,
               rig.name(), loaded.origin().c_str());
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("render", "Render a rig (default rig unless --rig) to PNG");
  myoface::cli::AddRigOption(cmd, &o->rig);
  cmd->add_option("--expression", o->expression, "Pose: a named expression of the rig");
  cmd->add_option("--contractions", o->contractions,
                  "Pose: name=value,... (applied on top of --expression)");
  cmd->add_option("--yaw", o->yaw, "Head turn in degrees (positive: face turns to its left)");
  cmd->add_option("--pitch", o->pitch, "Head tilt in degrees (positive: up)");
  cmd->add_option("--gaze-yaw", o->gaze_yaw,
                  "Eyes turned in degrees, relative to the head (positive: to the subject's left)")
      ->check(CLI::Range(-60.0, 60.0));
  cmd->add_option("--gaze-pitch", o->gaze_pitch, "Eyes turned in degrees (positive: up)")
      ->check(CLI::Range(-60.0, 60.0));
  cmd->add_option("--size", o->size, "Image (or contact-sheet tile) size in pixels")
      ->check(CLI::Range(32, 4096))
      ->capture_default_str();
  cmd->add_flag("--wireframe", o->wireframe, "Draw the visible triangle edges");
  cmd->add_flag("--muscles", o->muscles, "Draw the muscles (attachment -> insertion)");
  cmd->add_flag("--landmarks", o->landmarks, "Draw the feature points (rigid: blue)");
  cmd->add_flag("--contact-sheet", o->sheet, "Tile the rig's expressions, labelled");
  cmd->add_option("--expressions", o->expressions,
                  "Expressions for --contact-sheet (a,b,...; default: all of the rig's)");
  cmd->add_option("-o,--output", o->output, "PNG file to write")->required();
  cmd->callback([o, exit_code] { *exit_code = Run(*o); });
}

}  // namespace

MYOFACE_COMMAND("render", Setup);
