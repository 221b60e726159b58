// `myoface deform [--rig R] [--expression NAME] [--contractions name=value,...]
//  [--sequential] -o posed.obj`: poses a rig and writes the mesh as OBJ (vertex order =
// the rig's), so any tool can check or use a pose.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "contraction_args.h"
#include "myoface/rigc/obj_mesh.h"
#include "myoface/runtime/deformer.h"
#include "output_paths.h"
#include "rig_loading.h"

namespace {

struct Options {
  std::string rig;
  std::string expression;
  std::string contractions;
  std::string output;
  bool sequential = false;
  bool list = false;
};

void List(const myoface::Rig& rig, const std::string& origin) {
  std::printf("rig \"%s\" (%s): %u vertices, %u triangles\nmuscles:\n", rig.name(), origin.c_str(),
              rig.num_vertices(), rig.num_triangles());
  for (int i = 0; i < rig.num_muscles(); ++i) {
    const auto& m = rig.muscle(i);
    std::printf("  %-28s %-10s range [%g, %g]\n", m.name, myoface::MuscleKindName(m.params.kind),
                static_cast<double>(m.range_lo), static_cast<double>(m.range_hi));
  }
  std::printf("expressions:\n");
  for (int e = 0; e < rig.num_expressions(); ++e) std::printf("  %s\n", rig.expression(e).name);
}

int Run(const Options& o) {
  using namespace myoface;
  if (!cli::OutputPathsOk("myoface deform", {{"--rig", o.rig}}, {{"--output", o.output}}))
    return cli::kExitUsage;
  rigc::LoadedRig loaded;
  Status st = cli::LoadCommandRig(o.rig, &loaded);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface deform: %s\n", st.message());
    return cli::kExitError;
  }
  const Rig& rig = *loaded.rig();
  if (o.list) {
    List(rig, loaded.origin());
    return cli::kExitOk;
  }
  if (o.output.empty()) {
    std::fprintf(stderr, "myoface deform: -o/--output is required (or use --list)\n");
    return cli::kExitUsage;
  }

  std::vector<float> c;
  std::string error;
  if (!cli::PoseContractions(rig, o.expression, o.contractions, &c, &error)) {
    std::fprintf(stderr, "myoface deform: %s\n", error.c_str());
    return cli::kExitUsage;
  }
  for (int i = 0; i < rig.num_muscles(); ++i) {
    const auto& m = rig.muscle(i);
    if (c[i] < m.range_lo || c[i] > m.range_hi)
      std::fprintf(stderr, "myoface deform: warning: %s = %g is outside its range [%g, %g]\n",
                   m.name, static_cast<double>(c[i]), static_cast<double>(m.range_lo),
                   static_cast<double>(m.range_hi));
  }

  const size_t arena_bytes = Deformer::ArenaBytes(rig);
  std::unique_ptr<unsigned char[]> buffer(new unsigned char[arena_bytes + 64]);
  Arena arena(buffer.get(), arena_bytes + 64);
  Deformer deformer;
  st = deformer.Init(rig, &arena);
  std::vector<float> xyz(static_cast<size_t>(rig.num_vertices()) * 3);
  if (st.ok()) {
    deformer.set_mode(o.sequential ? DeformMode::kSequential : DeformMode::kTables);
    st = deformer.Deform(c.data(), xyz.data());
  }
  if (!st.ok()) {
    std::fprintf(stderr, "myoface deform: %s\n", st.message());
    return cli::kExitError;
  }

  std::vector<std::array<uint32_t, 3>> tris(rig.num_triangles());
  for (uint32_t t = 0; t < rig.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k) tris[t][k] = rig.triangles()[3 * t + k];
  std::string comment = "myoface deform: rig \"" + std::string(rig.name()) + "\"";
  if (!o.expression.empty()) comment += ", expression " + o.expression;
  comment += o.sequential ? ", sequential" : ", tables";
  comment += ", contractions";
  for (int i = 0; i < rig.num_muscles(); ++i)
    if (c[i] != 0.0f)
      comment += " " + std::string(rig.muscle(i).name) + "=" + rigc::FloatToText(c[i]);
  st = rigc::WriteObjMesh(o.output, xyz.data(), rig.num_vertices(), tris, comment);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface deform: %s\n", st.message());
    return cli::kExitError;
  }
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("deform",
                                 "Pose a rig with muscle contractions and write the mesh as OBJ "
                                 "(vertex order = the rig's)");
  myoface::cli::AddRigOption(cmd, &opts->rig);
  cmd->add_option("--expression", opts->expression,
                  "Start from this named expression's contractions (see --list)")
      ->type_name("NAME");
  cmd->add_option("--contractions", opts->contractions,
                  "Contractions name=value,... (set on top of --expression; others 0)")
      ->type_name("LIST");
  cmd->add_flag("--sequential", opts->sequential,
                "Original Parke-Waters mode: each muscle acts on the already moved vertices, "
                "in rig order (slow; default: precomputed tables, summed)");
  cmd->add_flag("--list", opts->list, "List the rig's muscles and expressions, then exit");
  cmd->add_option("-o,--output", opts->output, "OBJ file to write")->type_name("FILE");
  cmd->callback([opts, exit_code] { *exit_code = Run(*opts); });
}

}  // namespace

MYOFACE_COMMAND("deform", Setup);
