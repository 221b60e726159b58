#include "box_qp.h"

#include <cmath>

namespace myoface::solver_detail {

BoxQp::Result BoxQp::Solve(const MatM& H, const VecM& g, const float* lo, const float* hi,
                           VecM* x_io, int max_iterations) {
  VecM& x = *x_io;
  const int n = static_cast<int>(H.rows());
  Result result;
  // Feasible start: clamp the warm start; variables on a bound start active.
  for (int i = 0; i < n; ++i) {
    float v = x[i];
    if (!std::isfinite(v)) v = 0.0f;
    if (v <= lo[i]) {
      v = lo[i];
      state_[i] = kAtLo;
    } else if (v >= hi[i]) {
      v = hi[i];
      state_[i] = kAtHi;
    } else {
      state_[i] = kFree;
    }
    x[i] = v;
  }
  // Tolerance on multipliers, relative to the problem's scale, so that rounding noise does
  // not make the method release and re-add the same bound forever.
  const float scale = H.diagonal().cwiseAbs().maxCoeff() + g.cwiseAbs().maxCoeff() + 1e-30f;
  const float kkt_tol = 1e-6f * scale;

  for (int iter = 0; iter < max_iterations; ++iter) {
    result.iterations = iter + 1;
    int nf = 0;
    for (int i = 0; i < n; ++i) {
      if (state_[i] == kFree) free_index_[nf++] = i;
    }
    bool reached_subproblem_minimum = true;
    if (nf > 0) {
      // Equality-constrained subproblem: H_FF x_F = g_F - H_FB x_B.
      h_ff_.resize(nf, nf);
      rhs_.resize(nf);
      for (int a = 0; a < nf; ++a) {
        const int ia = free_index_[a];
        float r = g[ia];
        for (int j = 0; j < n; ++j) {
          if (state_[j] != kFree) r -= H(ia, j) * x[j];
        }
        rhs_[a] = r;
        for (int b = 0; b <= a; ++b) h_ff_(a, b) = H(ia, free_index_[b]);
      }
      llt_.compute(h_ff_);  // reads the lower triangle only
      if (llt_.info() != Eigen::Success) return result;
      llt_.solveInPlace(rhs_);  // rhs_ now holds the subproblem minimiser x_F*
      // Step from x_F towards x_F*; stop at the first bound crossed.
      float alpha = 1.0f;
      int blocking = -1;
      bool blocking_hi = false;
      for (int a = 0; a < nf; ++a) {
        const int i = free_index_[a];
        const float p = rhs_[a] - x[i];
        if (p < 0.0f && rhs_[a] < lo[i]) {
          const float t = (lo[i] - x[i]) / p;
          if (t < alpha) {
            alpha = t;
            blocking = i;
            blocking_hi = false;
          }
        } else if (p > 0.0f && rhs_[a] > hi[i]) {
          const float t = (hi[i] - x[i]) / p;
          if (t < alpha) {
            alpha = t;
            blocking = i;
            blocking_hi = true;
          }
        }
      }
      if (alpha < 0.0f) alpha = 0.0f;
      for (int a = 0; a < nf; ++a) {
        const int i = free_index_[a];
        x[i] += alpha * (rhs_[a] - x[i]);
      }
      if (blocking >= 0) {
        x[blocking] = blocking_hi ? hi[blocking] : lo[blocking];
        state_[blocking] = blocking_hi ? kAtHi : kAtLo;
        reached_subproblem_minimum = false;
      }
    }
    if (!reached_subproblem_minimum) continue;
    // At the subproblem minimiser: check the multipliers of the active bounds. The
    // gradient Hx - g must point out of the box at each active bound.
    grad_.noalias() = H.leftCols(n) * x;
    grad_ -= g;
    // Release every bound whose multiplier has the wrong sign (not only the worst one):
    // from a warm start several muscles typically switch on or off together, and freeing
    // them in one step saves a factorisation per muscle. Any that should stay bound are
    // re-added by the step-to-boundary above, and the loop ends only at a KKT point.
    int released = 0;
    for (int i = 0; i < n; ++i) {
      float violation = 0.0f;
      if (state_[i] == kAtLo) violation = -grad_[i];  // wants to increase
      if (state_[i] == kAtHi) violation = grad_[i];   // wants to decrease
      if (violation > kkt_tol) {
        state_[i] = kFree;
        ++released;
      }
    }
    if (released == 0) {
      result.converged = true;
      return result;
    }
  }
  return result;
}

}  // namespace myoface::solver_detail
