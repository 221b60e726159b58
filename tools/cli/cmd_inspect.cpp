// `myoface inspect [--rig R] [--px-per-mm S]`: summary of a rig (the built-in default rig
// unless --rig) and the observability of its muscles from the 68 landmarks in a frontal
// view: singular values and condition number of the feature matrix, and per muscle how
// much landmark motion it makes, how much of it no other muscle explains, and the
// contraction error 1 px of landmark noise causes (as % of its range).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "myoface/render/rig_observability.h"
#include "rig_loading.h"

namespace {

struct Options {
  std::string rig;
  double px_per_mm = 2.0;
};

int Run(const Options& o) {
  using namespace myoface;
  rigc::LoadedRig loaded;
  Status st = cli::LoadCommandRig(o.rig, &loaded);
  if (!st.ok()) {
    std::fprintf(stderr, "inspect: %s\n", st.message());
    return cli::kExitUsage;
  }
  const Rig& rig = *loaded.rig();
  int ibug = 0, rigid = 0, fdp = 0;
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    ibug += rig.feature_point(k).ibug >= 0;
    rigid += rig.feature_point(k).rigid != 0;
    fdp += rig.feature_point(k).fdp[0] != '\0';
  }
  std::printf("rig \"%s\" (%s), units %s\n", rig.name(), loaded.origin().c_str(), rig.units());
  std::printf(
      "  %u vertices, %u triangles, %d muscles, %d feature points (%d iBUG, %d FDP, %d rigid), %d "
      "expressions\n",
      rig.num_vertices(), rig.num_triangles(), rig.num_muscles(), rig.num_feature_points(), ibug,
      fdp, rigid, rig.num_expressions());
  if (ibug == 0) {
    std::printf("no iBUG-68 feature points: the landmark observability does not apply\n");
    return cli::kExitOk;
  }
  render::ObservabilityReport rep;
  st = render::ComputeObservability(rig, &rep);
  if (!st.ok()) {
    std::fprintf(stderr, "inspect: %s\n", st.message());
    return cli::kExitError;
  }
  std::printf(
      "feature matrix: %d x %d (x, y of each iBUG landmark per unit contraction, frontal view)\n",
      rep.rows, rep.muscles);
  std::printf("  rank %d of %d%s\n", rep.rank, rep.muscles,
              rep.rank == rep.muscles ? " (full column rank)" : "  ** RANK DEFICIENT **");
  std::printf("  singular values:");
  for (double s : rep.singular) std::printf(" %.3g", s);
  std::printf("\n  condition number %.1f; scaled by each muscle's range: %.1f\n", rep.condition,
              rep.condition_range);
  std::printf("  range-scaled singular values (mm over the full range):");
  for (double s : rep.singular_range) std::printf(" %.3g", s);
  std::printf(
      "\nper muscle (error: std of the contraction from 1 px landmark noise at %.2g px/mm, least "
      "squares):\n",
      o.px_per_mm);
  std::printf("  %-42s %8s %10s %10s %9s %10s\n", "muscle", "range", "|A_i| mm", "unique mm",
              "error %", "rigid mm");
  for (const auto& m : rep.per_muscle) {
    const double err = m.noise_gain / o.px_per_mm / m.range * 100.0;
    std::printf("  %-42s %8.3g %10.3f %10.3f %9.2f %10.3f\n", m.name.c_str(), m.range,
                m.column_norm, m.unique_norm, err, m.max_rigid_motion);
  }
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("inspect", "Summarise a rig and the observability of its muscles");
  myoface::cli::AddRigOption(cmd, &o->rig);
  cmd->add_option("--px-per-mm", o->px_per_mm,
                  "Image scale for the noise figures (2 px/mm: a face ~280 px wide)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([o, exit_code] { *exit_code = Run(*o); });
}

}  // namespace

MYOFACE_COMMAND("inspect", Setup);
