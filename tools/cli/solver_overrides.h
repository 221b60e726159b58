#pragma once
// The solver overrides `myoface eval-real` and `myoface eval-solver` share:
//   --sparsity RATE        SolverConfig::sparsity (0 = off)
//   --noise-cap PX         SolverConfig::prior_noise_cap_px
//   --expression-prior F   SolverConfig::expression_prior (1 = off)
// Each is declared once, with one help text, and applied by one ApplyTo: an option not
// given leaves the config's own value (a sentinel default marks "not given").
#include <CLI/CLI.hpp>

#include "myoface/solver/solver_config.h"

namespace myoface::cli {

struct SolverOverrides {
  float sparsity = -1.0f;          ///< < 0: not given (0 turns the prior off).
  float noise_cap = -1.0f;         ///< <= 0: not given.
  float expression_prior = -1.0f;  ///< <= 0: not given.

  /// Adds the three options to `cmd`; they are stored here, so this object must outlive
  /// the parse.
  void AddOptions(CLI::App* cmd);
  /// Sets each given override in `*config`.
  void ApplyTo(SolverConfig* config) const;
};

}  // namespace myoface::cli
