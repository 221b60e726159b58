#include "box_qp.h"

#include <cmath>

namespace myoface::solver_detail {

BoxQp::Result BoxQp::Solve(const MatM& H, const VecM& g, const float* lo, const float* hi,
                           VecM* x_io, int max_iterations) {
  VecM& x = *x_io;
  const int n = static_cast<int>(H.rows());
  Result result;
  for (int i = 0; i < n; ++i) {
    const float v = std::isfinite(x[i]) ? x[i] : 0.0f;
    state_[i] = v <= lo[i] ? kAtLo : v >= hi[i] ? kAtHi : kFree;
  }
  // Multiplier tolerance relative to the problem's scale, so rounding noise on a bound
  // variable's gradient does not count as a violation.
  const float scale = H.diagonal().cwiseAbs().maxCoeff() + g.cwiseAbs().maxCoeff() + 1e-30f;
  const float kkt_tol = 1e-6f * scale;
  int best_infeasible = n + 1;
  int backup_steps = 3;  // full switches allowed without progress before Murty's rule

  for (int iter = 0; iter < max_iterations; ++iter) {
    result.iterations = iter + 1;
    // Bound variables take their bound; the free ones solve H_FF x_F = g_F - H_FB x_B.
    // Most bound contractions sit at a bound of 0 (rest), so only the non-zero bound values
    // enter the right-hand side: keep their indices.
    int nf = 0, nb = 0;
    for (int i = 0; i < n; ++i) {
      if (state_[i] == kFree) {
        free_index_[nf++] = i;
        continue;
      }
      x[i] = state_[i] == kAtLo ? lo[i] : hi[i];
      if (x[i] != 0.0f) nonzero_index_[nb++] = i;
    }
    if (nf > 0) {
      h_ff_.resize(nf, nf);
      rhs_.resize(nf);
      for (int a = 0; a < nf; ++a) {
        const int ia = free_index_[a];
        float r = g[ia];
        for (int q = 0; q < nb; ++q) r -= H(ia, nonzero_index_[q]) * x[nonzero_index_[q]];
        rhs_[a] = r;
        for (int b = 0; b <= a; ++b) h_ff_(a, b) = H(ia, free_index_[b]);
      }
      llt_.compute(h_ff_);  // reads the lower triangle only
      if (llt_.info() != Eigen::Success) break;
      llt_.solveInPlace(rhs_);
      for (int a = 0; a < nf; ++a) x[free_index_[a]] = rhs_[a];
    }
    // KKT violations: free outside the box, or bound with the gradient pointing inwards.
    // The gradient (Hx - g) of a bound variable needs only the non-zero entries of x.
    int nnz = 0;
    for (int i = 0; i < n; ++i) {
      if (x[i] != 0.0f) nonzero_index_[nnz++] = i;
    }
    int infeasible = 0, last = -1;
    for (int i = 0; i < n; ++i) {
      bool bad = false;
      if (state_[i] == kFree) {
        bad = x[i] < lo[i] || x[i] > hi[i];
      } else {
        float gi = -g[i];
        for (int q = 0; q < nnz; ++q) gi += H(i, nonzero_index_[q]) * x[nonzero_index_[q]];
        bad = state_[i] == kAtLo ? gi < -kkt_tol : gi > kkt_tol;
      }
      if (bad) {
        ++infeasible;
        last = i;
        violated_[i] = true;
      } else {
        violated_[i] = false;
      }
    }
    if (infeasible == 0) {
      result.converged = true;
      return result;
    }
    auto flip = [&](int i) {
      if (state_[i] == kFree) {
        state_[i] = x[i] < lo[i] ? kAtLo : kAtHi;
      } else {
        state_[i] = kFree;
      }
    };
    if (infeasible < best_infeasible) {
      best_infeasible = infeasible;
      backup_steps = 3;
      for (int i = 0; i < n; ++i)
        if (violated_[i]) flip(i);
    } else if (backup_steps > 0) {
      --backup_steps;
      for (int i = 0; i < n; ++i)
        if (violated_[i]) flip(i);
    } else {
      flip(last);  // Murty: only the largest-index violator
    }
  }
  // Not converged within the cap: return a feasible point.
  for (int i = 0; i < n; ++i) x[i] = std::fmin(std::fmax(x[i], lo[i]), hi[i]);
  return result;
}

}  // namespace myoface::solver_detail
