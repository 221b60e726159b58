// `myoface deform [--rig R] [--expression NAME] [--contractions name=value,...]
//  [--sequential] -o posed.obj`: poses a rig and writes the mesh as OBJ (vertex order =
// the rig's), so any tool can check or use a pose.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "myoface/rigc/obj_mesh.h"
#include "myoface/runtime/deformer.h"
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

// "name=value,name=value" -> values set in `c` (which holds the expression's vector).
bool ParseContractions(const std::string& spec, const myoface::Rig& rig, std::vector<float>* c,
                       std::string* error) {
  size_t pos = 0;
  while (pos <= spec.size()) {
    size_t comma = spec.find(',', pos);
    if (comma == std::string::npos) comma = spec.size();
    const std::string item = spec.substr(pos, comma - pos);
    pos = comma + 1;
    if (item.empty()) {
      if (comma == spec.size()) break;
      *error = "empty item in --contractions \"" + spec + "\"";
      return false;
    }
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      *error = "expected name=value in --contractions, got \"" + item + "\"";
      return false;
    }
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    const int m = rig.FindMuscle(name.c_str());
    if (m < 0) {
      *error = "rig \"" + std::string(rig.name()) + "\" has no muscle \"" + name +
               "\" (see `myoface deform --list`)";
      return false;
    }
    char* end = nullptr;
    errno = 0;
    const float v = std::strtof(value.c_str(), &end);
    if (value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
      *error = "bad contraction value \"" + value + "\" for " + name;
      return false;
    }
    (*c)[static_cast<size_t>(m)] = v;
  }
  return true;
}

void List(const myoface::Rig& rig, const std::string& origin) {
  std::printf("rig \"%s\" (%s): %u vertices, %u triangles\nmuscles:\n", rig.name(),
              origin.c_str(), rig.num_vertices(), rig.num_triangles());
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

  std::vector<float> c(static_cast<size_t>(rig.num_muscles()), 0.0f);
  if (!o.expression.empty()) {
    const int e = rig.FindExpression(o.expression.c_str());
    if (e < 0) {
      std::fprintf(stderr, "myoface deform: rig \"%s\" has no expression \"%s\" (see --list)\n",
                   rig.name(), o.expression.c_str());
      return cli::kExitUsage;
    }
    const float* ec = rig.expression_contractions(e);
    c.assign(ec, ec + rig.num_muscles());
  }
  std::string error;
  if (!ParseContractions(o.contractions, rig, &c, &error)) {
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
    if (c[i] != 0.0f) comment += " " + std::string(rig.muscle(i).name) + "=" + rigc::FloatToText(c[i]);
  st = rigc::WriteObjMesh(o.output, xyz.data(), rig.num_vertices(), tris, comment);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface deform: %s\n", st.message());
    return cli::kExitError;
  }
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "deform", "Pose a rig with muscle contractions and write the mesh as OBJ "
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
