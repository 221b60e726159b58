#pragma once
// BoxQp: exact solver for the small box-constrained convex quadratic program
//   minimise 0.5 x'Hx - g'x   subject to lo <= x <= hi,   H symmetric positive definite,
// by block principal pivoting (Judice & Pires, "A block principal pivoting algorithm for
// large-scale strictly monotone linear complementarity problems", Computers & OR 1994,
// in its box-constrained form). Each iteration fixes a guess of which variables sit on
// which bound, solves the equality-constrained problem on the others with a Cholesky
// factorisation, and then switches *every* variable that violates the KKT conditions (a
// free one outside its box, or a bound one whose multiplier has the wrong sign). When
// switching all of them stops reducing their number, Murty's single-switch rule takes
// over for a few steps, which guarantees finite termination. It stops only at the KKT
// point, which for a convex problem is the global minimiser: exact, unlike clamping an
// unconstrained solution, and (unlike the one-bound-at-a-time active-set method) it needs
// few factorisations when many contractions switch on or off between frames.
#include <Eigen/Cholesky>

#include "eigen_types.h"

namespace myoface::solver_detail {

/// Box-constrained QP solver with workspaces of fixed maximum size (no heap use).
class BoxQp {
 public:
  /// Result of one solve.
  struct Result {
    int iterations = 0;      ///< Factorisations done.
    bool converged = false;  ///< KKT conditions hold (else x is clamped feasible, not optimal).
  };

  /// Solves the QP of dimension n = H.rows() (H full symmetric). `x` is the warm start on
  /// entry (a variable on or beyond a bound starts on it) and the minimiser on exit.
  /// lo/hi may be +-infinity.
  Result Solve(const MatM& H, const VecM& g, const float* lo, const float* hi, VecM* x,
               int max_iterations);

 private:
  enum State : unsigned char { kFree = 0, kAtLo = 1, kAtHi = 2 };
  State state_[kMaxUnknowns] = {};
  int free_index_[kMaxUnknowns] = {};
  int nonzero_index_[kMaxUnknowns] = {};
  MatM h_ff_;
  VecM rhs_;
  bool violated_[kMaxUnknowns] = {};
  Eigen::LLT<MatM> llt_;
};

}  // namespace myoface::solver_detail
