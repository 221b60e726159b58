// The solver overrides shared by eval-real and eval-solver (solver_overrides.h).
#include "solver_overrides.h"

namespace myoface::cli {

void SolverOverrides::AddOptions(CLI::App* cmd) {
  cmd->add_option("--sparsity", sparsity,
                  "Override the sparsity prior's rate (SolverConfig::sparsity, 0 = off)");
  cmd->add_option("--noise-cap", noise_cap,
                  "Override the priors' noise cap when displacements are measured from the "
                  "person's own neutral, px (SolverConfig::prior_noise_cap_px)");
  cmd->add_option("--expression-prior", expression_prior,
                  "Override the expression-informed prior's rate factor "
                  "(SolverConfig::expression_prior, 1 = off)")
      ->check(CLI::Range(0.01, 1.0));
}

void SolverOverrides::ApplyTo(SolverConfig* config) const {
  if (sparsity >= 0.0f) config->sparsity = sparsity;
  if (noise_cap > 0.0f) config->prior_noise_cap_px = noise_cap;
  if (expression_prior > 0.0f) config->expression_prior = expression_prior;
}

}  // namespace myoface::cli
