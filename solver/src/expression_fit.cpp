#include "expression_fit.h"

#include <cmath>

namespace myoface::solver_detail {

void ExpressionFit::Init(const SolverModel& model, const float* range, float intensity) {
  num_muscles_ = model.num_muscles;
  num_expressions_ = model.num_expressions;
  num_fit_ = 0;
  for (int m = 0; m < num_muscles_; ++m) inv_range_[m] = 1.0f / range[m];
  for (int e = 0; e < num_expressions_; ++e) {
    if (e == model.neutral_expression) continue;
    const float* v = model.expression_c + e * num_muscles_;
    float norm2 = 0.0f;
    for (int m = 0; m < num_muscles_; ++m) norm2 += v[m] * v[m];
    if (norm2 > 0.0f) fit_index_[num_fit_++] = e;
  }
  v_.setZero(num_muscles_, num_fit_);
  for (int j = 0; j < num_fit_; ++j) {
    const float* v = model.expression_c + fit_index_[j] * num_muscles_;
    for (int m = 0; m < num_muscles_; ++m) v_(m, j) = intensity * v[m] * inv_range_[m];
  }
  gram_.resize(num_fit_, num_fit_);
  gram_.noalias() = v_.transpose() * v_;
  // A tiny ridge keeps the Cholesky defined if two expressions are linearly dependent.
  const float ridge = num_fit_ > 0 ? 1e-6f * (gram_.trace() / num_fit_ + 1e-12f) : 0.0f;
  gram_.diagonal().array() += ridge;
  for (int j = 0; j < num_fit_; ++j) {
    lo_[j] = 0.0f;
    hi_[j] = 1.0f;
  }
  rhs_.setZero(num_fit_);
  shifted_.setZero(num_fit_);
  w_.setZero(num_fit_);
  w_try_.setZero(num_fit_);
}

void ExpressionFit::Fit(const float* c, float* weight_out, int* top, float* confidence) {
  for (int e = 0; e < num_expressions_; ++e) weight_out[e] = 0.0f;
  *top = -1;
  *confidence = 1.0f;
  if (num_fit_ == 0) return;
  for (int j = 0; j < num_fit_; ++j) {
    float r = 0.0f;
    for (int m = 0; m < num_muscles_; ++m) r += v_(m, j) * c[m] * inv_range_[m];
    rhs_[j] = r;
  }
  w_.setZero(num_fit_);
  qp_.Solve(gram_, rhs_, lo_, hi_, &w_, 8 * num_fit_ + 8);
  float sum = w_.sum();
  if (sum > 1.0f) {
    // Sum constraint active: minimise 0.5 w'Gw - (b - nu 1)'w over the box; sum(w(nu)) is
    // non-increasing in nu, w(0) sums above 1 and w(max b) = 0. Bisect for sum = 1.
    float nu_lo = 0.0f, nu_hi = rhs_.maxCoeff();
    for (int it = 0; it < 30; ++it) {
      const float nu = 0.5f * (nu_lo + nu_hi);
      shifted_ = rhs_.array() - nu;
      w_try_ = w_;
      qp_.Solve(gram_, shifted_, lo_, hi_, &w_try_, 8 * num_fit_ + 8);
      if (w_try_.sum() > 1.0f) {
        nu_lo = nu;
      } else {
        nu_hi = nu;
        w_ = w_try_;
      }
      if (nu_hi - nu_lo < 1e-6f * (1.0f + nu_hi)) break;
    }
    shifted_ = rhs_.array() - nu_hi;
    qp_.Solve(gram_, shifted_, lo_, hi_, &w_, 8 * num_fit_ + 8);
    sum = w_.sum();
    if (sum > 1.0f) {
      w_ /= sum;  // rounding only
      sum = 1.0f;
    }
  }
  float best = 1.0f - sum;  // neutral
  for (int j = 0; j < num_fit_; ++j) {
    const float w = std::isfinite(w_[j]) ? w_[j] : 0.0f;
    weight_out[fit_index_[j]] = w;
    if (w > best) {
      best = w;
      *top = fit_index_[j];
    }
  }
  *confidence = best;
}

}  // namespace myoface::solver_detail
