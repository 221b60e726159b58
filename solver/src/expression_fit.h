#pragma once
// ExpressionFit: expresses a contraction vector as a non-negative mix of the rig's named
// expressions. Solves  min || sum_e w_e v_e - c ||^2  (each muscle measured in units of its
// range) subject to w_e >= 0 and sum_e w_e <= 1; the neutral weight is 1 - sum. The box
// part is an exact active-set QP; when the box solution sums above 1 the sum constraint is
// active and its multiplier is found by bisection (the sum is monotone in it).
#include "box_qp.h"
#include "eigen_types.h"
#include "myoface/solver/solver_model.h"

namespace myoface::solver_detail {

/// The expression-weight fit with precomputed normal matrix (built at init).
class ExpressionFit {
 public:
  /// Precomputes the fit for the model's expressions (all but the neutral one, and only
  /// those with a non-zero vector). `range` is hi - lo per muscle. Each expression vector
  /// is taken at `intensity` times the rig's (the share of a prototype a typical posed
  /// expression reaches), so such an expression reads with weight ~1.
  void Init(const SolverModel& model, const float* range, float intensity);
  /// Fits contraction vector c: weight_out[e] per rig expression (0 for neutral/unused),
  /// *top = best expression or -1 for neutral, *confidence = the winning weight.
  void Fit(const float* c, float* weight_out, int* top, float* confidence);

 private:
  int num_muscles_ = 0;
  int num_expressions_ = 0;  // rig expressions
  int num_fit_ = 0;          // expressions in the fit
  int fit_index_[kMaxExpressions] = {};
  float inv_range_[kMaxMuscles] = {};
  MatM v_;     // M x num_fit, expression vectors / range
  MatM gram_;  // num_fit x num_fit
  VecM rhs_, shifted_, w_, w_try_;
  float lo_[kMaxMuscles] = {}, hi_[kMaxMuscles] = {};
  BoxQp qp_;
};

}  // namespace myoface::solver_detail
