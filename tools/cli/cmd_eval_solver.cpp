// `myoface eval-solver [--rig R] [--draws N] [--seed S] [--noise 0,0.5,1,2] ...`: accuracy
// of the solver on synthetic frames made from the rig itself (random sparse contractions
// within the ranges, random head poses, a face of --face-width pixels, Gaussian landmark
// noise), with the pose unknown; prints contraction MAE (% of range), pose error and
// reprojection error for the bounded least-squares method and the paper's eq. (4).
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/solver_accuracy.h"
#include "rig_loading.h"
#include "solver_overrides.h"

namespace {

struct Options {
  std::string rig;
  int draws = 200;
  unsigned seed = 1;
  std::string noise = "0,0.5,1,2";
  float face_width = 200.0f;
  float active = 0.25f;
  std::string method = "both";
  float lambda = -1.0f;
  myoface::cli::SolverOverrides solver;  // --sparsity, --noise-cap, --expression-prior
  float eps = -1.0f;
  int alternations = 0;
  bool per_muscle = false;
  bool video = false;
  bool calibrated = false;
  float jump_tol = -1.0f;
  bool no_auto_neutral = false;
};

bool ParseNoise(const std::string& spec, std::vector<float>* out) {
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const float v = std::strtof(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v >= 0.0f)) return false;
    out->push_back(v);
  }
  return !out->empty();
}

int Run(const Options& o) {
  using namespace myoface;
  std::vector<float> noise;
  if (!ParseNoise(o.noise, &noise)) {
    std::fprintf(stderr,
                 "myoface eval-solver: --noise wants comma-separated sigmas >= 0, got \"%s\"\n",
                 o.noise.c_str());
    return cli::kExitUsage;
  }
  if (o.method != "both" && o.method != "lsq" && o.method != "eq4") {
    std::fprintf(stderr, "myoface eval-solver: --method must be lsq, eq4 or both\n");
    return cli::kExitUsage;
  }
  rigc::LoadedRig loaded;
  Status st = cli::LoadCommandRig(o.rig, &loaded);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface eval-solver: %s\n", st.message());
    return cli::kExitError;
  }
  const Rig& rig = *loaded.rig();
  const size_t bytes = RigSolverBinding::ArenaBytes(rig);
  std::unique_ptr<unsigned char[]> buffer(new unsigned char[bytes]);
  Arena arena(buffer.get(), bytes);
  auto binding = std::make_unique<RigSolverBinding>();
  st = binding->Init(rig, &arena);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface eval-solver: %s\n", st.message());
    return cli::kExitError;
  }
  const SolverModel& model = binding->model();
  int mapped = 0;
  for (int k = 0; k < model.num_points; ++k) mapped += model.landmark_index[k] >= 0;
  std::printf("rig \"%s\" (%s): %d muscles, %d feature points (%d mapped to landmarks)\n",
              rig.name(), loaded.origin().c_str(), model.num_muscles, model.num_points, mapped);
  std::printf(
      "%d draws per row, seed %u, face %.0f px wide, muscle active with p = %.2f, "
      "poses: frontal, or yaw +-30 pitch +-20 roll +-15 deg; %s\n\n",
      o.draws, o.seed, static_cast<double>(o.face_width), static_cast<double>(o.active),
      o.video ? "video: each draw warm-started from the one before" : "each draw solved cold");
  std::printf("%-6s %-5s %-8s %10s %10s %10s %10s %10s %8s\n", "method", "sigma", "pose",
              "MAE %rng", "max %rng", "pose deg", "pose max", "reproj px", "invalid");
  const SolverMethod methods[2] = {SolverMethod::kBoundedLeastSquares, SolverMethod::kPaperEq4};
  for (float sigma : noise) {
    for (int posed = 0; posed < 2; ++posed) {
      for (SolverMethod method : methods) {
        if (o.method != "both" && o.method != SolverMethodName(method)) continue;
        SolverConfig config;
        config.method = method;
        if (o.lambda >= 0.0f) config.lambda = o.lambda;
        o.solver.ApplyTo(&config);
        if (o.eps >= 0.0f) config.reweight_eps = o.eps;
        if (o.alternations > 0) config.alternations = o.alternations;
        if (o.jump_tol >= 0.0f) config.jump_tol = o.jump_tol;
        if (o.no_auto_neutral) config.auto_neutral = false;
        AccuracyEvalConfig eval;
        eval.draws = o.draws;
        eval.seed = o.seed;
        eval.noise_px = sigma;
        eval.frontal = posed == 0;
        eval.face_width_px = o.face_width;
        eval.active_probability = o.active;
        eval.video = o.video;
        eval.calibrated = o.calibrated;
        AccuracyResult r;
        st = EvaluateSolverAccuracy(model, config, eval, &r);
        if (!st.ok()) {
          std::fprintf(stderr, "myoface eval-solver: %s\n", st.message());
          return cli::kExitError;
        }
        std::printf("%-6s %-5.1f %-8s %10.3f %10.2f %10.3f %10.3f %10.3f %8d\n",
                    SolverMethodName(method), static_cast<double>(sigma),
                    posed ? "posed" : "frontal", 100.0 * r.contraction_mae,
                    100.0 * r.contraction_max, r.pose_error_deg, r.pose_error_max_deg,
                    r.reprojection_px, r.invalid);
        if (o.per_muscle) {
          std::printf("    %-42s %8s %10s %10s\n", "muscle", "active", "MAE act %", "MAE rest %");
          for (int m = 0; m < model.num_muscles; ++m) {
            std::printf("    %-42s %8d %10.2f %10.2f\n", rig.muscle(m).name,
                        r.muscle_active_draws[m], 100.0 * r.muscle_mae_active[m],
                        100.0 * r.muscle_mae_rest[m]);
          }
        }
      }
    }
  }
  std::printf(
      "\nMAE: mean |c - c_true| / range over muscles and draws; pose: angle of "
      "R_est R_true^T; reproj: RMS distance of the fitted feature points to the "
      "noise-free landmarks.\n");
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("eval-solver", "Solver accuracy on synthetic frames made from the rig");
  myoface::cli::AddRigOption(cmd, &opts->rig);
  cmd->add_option("--draws", opts->draws, "Frames per table row")->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", opts->seed, "Random seed (same seed, same frames)");
  cmd->add_option("--noise", opts->noise, "Comma-separated landmark noise sigmas, px");
  cmd->add_option("--face-width", opts->face_width, "Face width in the image, px")
      ->check(CLI::Range(10.0, 10000.0));
  cmd->add_option("--active", opts->active, "Probability that a muscle is active in a draw")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--method", opts->method, "lsq, eq4 or both");
  cmd->add_option("--lambda", opts->lambda, "Override the ridge weight (SolverConfig::lambda)");
  opts->solver.AddOptions(cmd);
  cmd->add_option("--eps", opts->eps,
                  "Override the log penalty's eps (SolverConfig::reweight_eps, 0 = plain L1)");
  cmd->add_flag("--per-muscle", opts->per_muscle, "Per muscle: MAE when active and when at rest");
  cmd->add_flag("--calibrated", opts->calibrated,
                "Calibrate the solver on the rig's own neutral (frontal, noise-free) first");
  cmd->add_flag("--video", opts->video,
                "Draws as consecutive 30 fps frames, each warm-started from the one before");
  cmd->add_flag("--no-auto-neutral", opts->no_auto_neutral,
                "SolverConfig::auto_neutral off (with --video: the warm start alone)");
  cmd->add_option("--jump-tol", opts->jump_tol,
                  "Override SolverConfig::jump_tol (0 = a warm start is never re-solved cold)");
  cmd->add_option("--alternations", opts->alternations, "Override the iteration count");
  cmd->callback([opts, exit_code] { *exit_code = Run(*opts); });
}

}  // namespace

MYOFACE_COMMAND("eval-solver", Setup);
