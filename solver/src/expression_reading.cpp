#include "myoface/solver/expression_reading.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace myoface {

const char* const kReadingClassNames[kReadingClasses] = {
    "neutral", "happiness", "sadness", "surprise", "anger", "disgust", "fear"};

bool ReadingSlots(const SolverModel& model, int* slot_of_point) {
  bool seen[kReadingPoints] = {};
  for (int k = 0; k < model.num_points; ++k) {
    const int li = model.landmark_index[k];
    const bool in = li >= kReadingFirstLandmark && li <= kReadingLastLandmark;
    slot_of_point[k] = in ? li - kReadingFirstLandmark : -1;
    // Two points on one landmark: the first one is read.
    if (in && seen[li - kReadingFirstLandmark]) slot_of_point[k] = -1;
    if (in) seen[li - kReadingFirstLandmark] = true;
  }
  for (bool s : seen) {
    if (!s) return false;
  }
  return true;
}

Status MakeExpressionReadingKey(const SolverModel& model, const int* class_expression,
                                ExpressionReadingKey* out) {
  int slot[kMaxLandmarks];
  if (!ReadingSlots(model, slot)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "expression reading: the rig has no feature point for some of the "
                         "iBUG landmarks %d..%d",
                         kReadingFirstLandmark, kReadingLastLandmark);
  }
  *out = ExpressionReadingKey();
  out->num_muscles = model.num_muscles;
  for (int k = 0; k < model.num_points; ++k) {
    if (slot[k] < 0) continue;
    out->neutral_xy[2 * slot[k]] = model.neutral_xyz[3 * k];
    out->neutral_xy[2 * slot[k] + 1] = model.neutral_xyz[3 * k + 1];
  }
  for (int c = 1; c < kReadingClasses; ++c) {
    const int e = class_expression[c];
    if (e < 0 || e >= model.num_expressions) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "expression reading: the rig has no \"%s\" expression",
                           kReadingClassNames[c]);
    }
    for (int m = 0; m < model.num_muscles; ++m) {
      out->prototype[c][m] = model.expression_c[e * model.num_muscles + m];
    }
  }
  return Status::Ok();
}

bool ExpressionReadingMatches(const ExpressionReadingKey& key, const SolverModel& model,
                              int* class_expression) {
  if (key.num_muscles != model.num_muscles || model.num_muscles <= 0) return false;
  int slot[kMaxLandmarks];
  if (!ReadingSlots(model, slot)) return false;
  constexpr float kTol = 1e-3f;  // model units; the table prints 6 significant digits
  for (int k = 0; k < model.num_points; ++k) {
    if (slot[k] < 0) continue;
    if (std::fabs(key.neutral_xy[2 * slot[k]] - model.neutral_xyz[3 * k]) > kTol ||
        std::fabs(key.neutral_xy[2 * slot[k] + 1] - model.neutral_xyz[3 * k + 1]) > kTol) {
      return false;
    }
  }
  class_expression[0] = -1;
  for (int c = 1; c < kReadingClasses; ++c) {
    class_expression[c] = -1;
    for (int e = 0; e < model.num_expressions && class_expression[c] < 0; ++e) {
      bool same = true;
      for (int m = 0; m < model.num_muscles && same; ++m) {
        const float v = model.expression_c[e * model.num_muscles + m];
        same = std::fabs(v - key.prototype[c][m]) <= kTol * (1.0f + std::fabs(v));
      }
      if (same) class_expression[c] = e;
    }
    if (class_expression[c] < 0) return false;
  }
  return true;
}

void ReadExpression(const ExpressionReadingTable& table, const float* features,
                    float* class_weight) {
  float score[kReadingClasses];
  float best = -INFINITY;
  for (int c = 0; c < kReadingClasses; ++c) {
    float s = table.bias[c];
    for (int f = 0; f < kReadingFeatures; ++f) s += table.weight[c][f] * features[f];
    score[c] = std::isfinite(s) ? s : -INFINITY;
    best = std::max(best, score[c]);
  }
  if (!std::isfinite(best)) {
    // Nothing readable (non-finite features): all neutral.
    for (int c = 0; c < kReadingClasses; ++c) class_weight[c] = c == 0 ? 1.0f : 0.0f;
    return;
  }
  float sum = 0.0f;
  for (int c = 0; c < kReadingClasses; ++c) {
    class_weight[c] = std::exp(score[c] - best);
    sum += class_weight[c];
  }
  for (int c = 0; c < kReadingClasses; ++c) class_weight[c] /= sum;
}

Status FitExpressionReading(const float* features, const int* labels, int num_samples,
                            float shrinkage, ExpressionReadingTable* out) {
  constexpr int D = kReadingFeatures, C = kReadingClasses;
  if (!(shrinkage > 0.0f && shrinkage <= 1.0f)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "expression reading fit: shrinkage %g is not in (0, 1]",
                         static_cast<double>(shrinkage));
  }
  using MatD = Eigen::MatrixXd;
  using VecD = Eigen::VectorXd;
  std::vector<int> count(C, 0);
  MatD mean = MatD::Zero(D, C);
  for (int i = 0; i < num_samples; ++i) {
    if (labels[i] < 0 || labels[i] >= C) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "expression reading fit: sample %d has label %d (want 0..%d)", i,
                           labels[i], C - 1);
    }
    for (int f = 0; f < D; ++f) {
      const float x = features[static_cast<size_t>(i) * D + f];
      if (!std::isfinite(x)) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "expression reading fit: sample %d feature %d is not finite", i, f);
      }
      mean(f, labels[i]) += x;
    }
    ++count[labels[i]];
  }
  for (int c = 0; c < C; ++c) {
    if (count[c] == 0) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "expression reading fit: no sample of \"%s\"", kReadingClassNames[c]);
    }
    mean.col(c) /= count[c];
  }
  // Standardise by the pooled within-class spread (centred on the mean of the class
  // means), so the shrinkage target treats every feature alike whatever its scale.
  const VecD centre = mean.rowwise().mean();
  MatD z(D, num_samples);
  for (int i = 0; i < num_samples; ++i) {
    for (int f = 0; f < D; ++f) {
      z(f, i) = features[static_cast<size_t>(i) * D + f] - mean(f, labels[i]);
    }
  }
  VecD sd = (z.array().square().rowwise().sum() / std::max(1, num_samples - C)).sqrt();
  // A feature that never varies within a class (a constant) gets a floor, not a 1/0.
  const double floor = 1e-3 * std::max(1e-9, sd.mean());
  for (int f = 0; f < D; ++f) sd[f] = std::max(sd[f], floor);
  for (int i = 0; i < num_samples; ++i) z.col(i) = z.col(i).cwiseQuotient(sd);
  MatD cov = z * z.transpose() / std::max(1, num_samples - C);
  const double target = cov.diagonal().mean();
  cov *= 1.0 - shrinkage;
  cov.diagonal().array() += shrinkage * target;
  const Eigen::LDLT<MatD> ldlt(cov);
  if (ldlt.info() != Eigen::Success) {
    return Status::Error(StatusCode::kInternal,
                         "expression reading fit: covariance not invertible");
  }
  *out = ExpressionReadingTable();
  for (int c = 0; c < C; ++c) {
    const VecD mu = (mean.col(c) - centre).cwiseQuotient(sd);
    const VecD w = ldlt.solve(mu);
    // score_c(x) = w . (x - centre) / sd - 0.5 w . mu, folded into x's own units.
    double bias = -0.5 * w.dot(mu);
    for (int f = 0; f < D; ++f) {
      const double wf = w[f] / sd[f];
      out->weight[c][f] = static_cast<float>(wf);
      bias -= wf * centre[f];
    }
    out->bias[c] = static_cast<float>(bias);
  }
  return Status::Ok();
}

}  // namespace myoface
