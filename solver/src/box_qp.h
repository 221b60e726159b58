#pragma once
// BoxQp: exact solver for the small box-constrained convex quadratic program
//   minimise 0.5 x'Hx - g'x   subject to lo <= x <= hi,   H symmetric positive definite,
// by the primal active-set method (Nocedal & Wright, Numerical Optimization, §16.5). Each
// iteration solves the equality-constrained problem on the free variables with a Cholesky
// factorisation, then either steps to the first bound it would cross (adding it to the
// active set) or, at the subproblem's minimiser, releases the bounds whose multipliers have
// the wrong sign. It terminates at the KKT point, which for a convex problem is the
// global minimiser, so the answer is exact, unlike clamping an unconstrained solution.
#include <Eigen/Cholesky>

#include "eigen_types.h"

namespace myoface::solver_detail {

/// Box-constrained QP solver with workspaces of fixed maximum size (no heap use).
class BoxQp {
 public:
  /// Result of one solve.
  struct Result {
    int iterations = 0;
    bool converged = false;  ///< KKT conditions hold (else x is feasible but not optimal).
  };

  /// Solves the QP of dimension n = H.rows(). `x` is the warm start on entry (clamped
  /// into the box) and the minimiser on exit. lo/hi may be +-infinity.
  Result Solve(const MatM& H, const VecM& g, const float* lo, const float* hi, VecM* x,
               int max_iterations);

 private:
  enum State : unsigned char { kFree = 0, kAtLo = 1, kAtHi = 2 };
  State state_[kMaxUnknowns] = {};
  int free_index_[kMaxUnknowns] = {};
  MatM h_ff_;
  VecM rhs_;
  VecM grad_;
  Eigen::LLT<MatM> llt_;
};

}  // namespace myoface::solver_detail
