#include "myoface/solver/expression_reading_fit.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace myoface {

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

const char* ReadingModelName(ReadingModel model) {
  switch (model) {
    case ReadingModel::kLogistic:
      return "logistic";
    case ReadingModel::kLda:
      return "lda";
  }
  return "unknown";
}

namespace {

using MatD = Eigen::MatrixXd;
using VecD = Eigen::VectorXd;
constexpr int D = kReadingFeatures, C = kReadingClasses;

// Checks the samples and counts each class.
Status CheckSamples(const float* features, const int* labels, int num_samples,
                    std::vector<int>* count) {
  count->assign(C, 0);
  for (int i = 0; i < num_samples; ++i) {
    if (labels[i] < 0 || labels[i] >= C) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "expression reading fit: sample %d has label %d (want 0..%d)", i,
                           labels[i], C - 1);
    }
    for (int f = 0; f < D; ++f) {
      if (!std::isfinite(features[static_cast<size_t>(i) * D + f])) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "expression reading fit: sample %d feature %d is not finite", i, f);
      }
    }
    ++(*count)[labels[i]];
  }
  for (int c = 0; c < C; ++c) {
    if ((*count)[c] == 0) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "expression reading fit: no sample of \"%s\"", kReadingClassNames[c]);
    }
  }
  return Status::Ok();
}

// score_c = w_c . (x - centre) / sd + b_c, folded into x's own units.
void Fold(const MatD& w, const VecD& b, const VecD& centre, const VecD& sd,
          ExpressionReadingTable* out) {
  *out = ExpressionReadingTable();
  for (int c = 0; c < C; ++c) {
    double bias = b[c];
    for (int f = 0; f < D; ++f) {
      const double wf = w(f, c) / sd[f];
      out->weight[c][f] = static_cast<float>(wf);
      bias -= wf * centre[f];
    }
    out->bias[c] = static_cast<float>(bias);
  }
}

// A feature that never varies (a constant) gets a floor, not a 1/0.
void FloorSpread(VecD* sd) {
  const double floor = 1e-3 * std::max(1e-9, sd->mean());
  for (int f = 0; f < D; ++f) (*sd)[f] = std::max((*sd)[f], floor);
}

Status FitLda(const float* features, const int* labels, int n, const std::vector<int>& count,
              float shrinkage, ExpressionReadingTable* out) {
  if (!(shrinkage > 0.0f && shrinkage <= 1.0f)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "expression reading fit: shrinkage %g is not in (0, 1]",
                         static_cast<double>(shrinkage));
  }
  MatD mean = MatD::Zero(D, C);
  for (int i = 0; i < n; ++i) {
    for (int f = 0; f < D; ++f) mean(f, labels[i]) += features[static_cast<size_t>(i) * D + f];
  }
  for (int c = 0; c < C; ++c) mean.col(c) /= count[c];
  // Standardise by the pooled within-class spread (centred on the mean of the class
  // means), so the shrinkage target treats every feature alike whatever its scale.
  const VecD centre = mean.rowwise().mean();
  MatD z(D, n);
  for (int i = 0; i < n; ++i) {
    for (int f = 0; f < D; ++f)
      z(f, i) = features[static_cast<size_t>(i) * D + f] - mean(f, labels[i]);
  }
  VecD sd = (z.array().square().rowwise().sum() / std::max(1, n - C)).sqrt();
  FloorSpread(&sd);
  for (int i = 0; i < n; ++i) z.col(i) = z.col(i).cwiseQuotient(sd);
  MatD cov = z * z.transpose() / std::max(1, n - C);
  const double target = cov.diagonal().mean();
  cov *= 1.0 - shrinkage;
  cov.diagonal().array() += shrinkage * target;
  const Eigen::LDLT<MatD> ldlt(cov);
  if (ldlt.info() != Eigen::Success) {
    return Status::Error(StatusCode::kInternal,
                         "expression reading fit: covariance not invertible");
  }
  MatD w(D, C);
  VecD b(C);
  for (int c = 0; c < C; ++c) {
    const VecD mu = (mean.col(c) - centre).cwiseQuotient(sd);
    w.col(c) = ldlt.solve(mu);
    b[c] = -0.5 * w.col(c).dot(mu);
  }
  Fold(w, b, centre, sd, out);
  return Status::Ok();
}

// Minimises (1/n) sum_i -log p(label_i | x_i) + (l2 / 2) |W|^2 over W (D x C) and the
// biases, with p the softmax of W' z + b on standardised z. Nesterov-accelerated gradient
// descent with step 1/L, L = Boehning's bound of the Hessian, 0.5 * lambda_max(Z'Z / n) + l2
// (the loss is convex and L-smooth, so this converges without a line search).
Status FitLogistic(const float* features, const int* labels, int n, float l2, int iterations,
                   ExpressionReadingTable* out) {
  if (!(l2 > 0.0f) || iterations < 1) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "expression reading fit: l2 %g must be > 0 and iterations %d >= 1",
                         static_cast<double>(l2), iterations);
  }
  MatD z(n, D + 1);
  for (int i = 0; i < n; ++i) {
    for (int f = 0; f < D; ++f) z(i, f) = features[static_cast<size_t>(i) * D + f];
  }
  const VecD centre = z.leftCols(D).colwise().mean().transpose();
  VecD sd = ((z.leftCols(D).rowwise() - centre.transpose()).array().square().colwise().sum() /
             std::max(1, n - 1))
                .sqrt()
                .transpose();
  FloorSpread(&sd);
  for (int f = 0; f < D; ++f) z.col(f) = (z.col(f).array() - centre[f]) / sd[f];
  z.col(D).setOnes();
  MatD y = MatD::Zero(n, C);
  for (int i = 0; i < n; ++i) y(i, labels[i]) = 1.0;
  // lambda_max of Z'Z / n by power iteration.
  const MatD gram = z.transpose() * z / n;
  VecD v = VecD::Ones(D + 1).normalized();
  double lambda = 0.0;
  for (int it = 0; it < 100; ++it) {
    const VecD gv = gram * v;
    lambda = gv.norm();
    v = gv / lambda;
  }
  const double step = 1.0 / (0.5 * lambda + l2);
  MatD w = MatD::Zero(D + 1, C), w_prev = w, look = w, grad(D + 1, C), p(n, C);
  double t = 1.0;
  for (int it = 0; it < iterations; ++it) {
    p.noalias() = z * look;
    for (int i = 0; i < n; ++i) {
      const double m = p.row(i).maxCoeff();
      p.row(i) = (p.row(i).array() - m).exp();
      p.row(i) /= p.row(i).sum();
    }
    grad.noalias() = z.transpose() * (p - y) / n;
    grad.topRows(D) += l2 * look.topRows(D);
    w_prev = w;
    w = look - step * grad;
    const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    look = w + ((t - 1.0) / t_next) * (w - w_prev);
    t = t_next;
    // Converged: the step no longer moves any weight noticeably.
    if ((w - w_prev).cwiseAbs().maxCoeff() < 1e-7) break;
  }
  Fold(w.topRows(D), w.row(D).transpose(), centre, sd, out);
  return Status::Ok();
}

}  // namespace

namespace {

// Mean -log softmax(beta * score)[label] over the usable samples.
double TemperatureLoss(const float* scores, const int* labels, int n, double beta) {
  double sum = 0.0;
  int used = 0;
  for (int i = 0; i < n; ++i) {
    const float* s = scores + static_cast<size_t>(i) * C;
    if (labels[i] < 0 || labels[i] >= C || !std::isfinite(s[labels[i]])) continue;
    double best = -INFINITY;
    for (int c = 0; c < C; ++c) {
      if (std::isfinite(s[c])) best = std::max(best, beta * s[c]);
    }
    double z = 0.0;
    for (int c = 0; c < C; ++c) {
      if (std::isfinite(s[c])) z += std::exp(beta * s[c] - best);
    }
    sum += best + std::log(z) - beta * s[labels[i]];
    ++used;
  }
  return used ? sum / used : 0.0;
}

// The median of `v` (sorted in place); v not empty.
double Median(std::vector<double>* v) {
  std::sort(v->begin(), v->end());
  const size_t m = v->size() / 2;
  return v->size() % 2 ? (*v)[m] : 0.5 * ((*v)[m - 1] + (*v)[m]);
}

// Whether the weights softmax(beta * score) meet the floors (FitReadingTemperature): per
// expression the median weight of its samples read right, and the median neutral weight of
// the neutral samples — pooled without `groups`, else per group, over the groups most of
// whose neutral samples are read neutral.
bool MeetsFloors(const float* scores, const int* labels, const int* groups, int n, double beta,
                 float neutral_floor, float expression_floor) {
  std::vector<double> right[C];
  // Per group (0 without groups): its neutral samples' neutral weights, and how many of
  // them are read neutral.
  std::map<int, std::vector<double>> neutral;
  std::map<int, int> neutral_read;
  for (int i = 0; i < n; ++i) {
    const float* s = scores + static_cast<size_t>(i) * C;
    int best = -1;
    for (int c = 0; c < C; ++c) {
      if (std::isfinite(s[c]) && (best < 0 || s[c] > s[best])) best = c;
    }
    if (best < 0 || labels[i] < 0 || labels[i] >= C) continue;
    // A neutral sample counts whatever it reads as; an expression's only when read right.
    const int w = labels[i] == 0 ? 0 : best;
    if (w != labels[i] || !std::isfinite(s[w])) continue;
    double z = 0.0;
    for (int c = 0; c < C; ++c) {
      if (std::isfinite(s[c])) z += std::exp(beta * (s[c] - s[w]));
    }
    if (w == 0) {
      const int g = groups ? groups[i] : 0;
      neutral[g].push_back(1.0 / z);
      neutral_read[g] += best == 0;
    } else {
      right[w].push_back(1.0 / z);
    }
  }
  for (int c = 1; c < C; ++c) {
    if (!right[c].empty() && Median(&right[c]) < expression_floor) return false;
  }
  for (auto& [g, v] : neutral) {
    // A group whose neutral samples mostly read as an expression cannot be lifted by the
    // temperature (their neutral weight falls with it): not a floor on the weights' shape.
    if (groups && 2 * neutral_read[g] <= static_cast<int>(v.size())) continue;
    if (Median(&v) < neutral_floor) return false;
  }
  return true;
}

}  // namespace

Status FitReadingTemperature(const float* scores, const int* labels, int num_samples,
                             float* temperature, float neutral_floor, float expression_floor,
                             const int* groups) {
  int used = 0;
  for (int i = 0; i < num_samples; ++i) {
    used += labels[i] >= 0 && labels[i] < C &&
            std::isfinite(scores[static_cast<size_t>(i) * C + labels[i]]);
  }
  if (used == 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "reading temperature: no sample with a finite labelled score");
  }
  // Golden-section search on beta = 1 / T (the loss is convex in beta).
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = 0.01, b = 20.0;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = TemperatureLoss(scores, labels, num_samples, x1);
  double f2 = TemperatureLoss(scores, labels, num_samples, x2);
  for (int it = 0; it < 80 && b - a > 1e-6; ++it) {
    if (f1 <= f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = TemperatureLoss(scores, labels, num_samples, x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = TemperatureLoss(scores, labels, num_samples, x2);
    }
  }
  double beta = 0.5 * (a + b);
  if (!MeetsFloors(scores, labels, groups, num_samples, beta, neutral_floor, expression_floor)) {
    // The smallest beta above the unconstrained one that meets the floors.
    double lo = beta, hi = 20.0;
    if (!MeetsFloors(scores, labels, groups, num_samples, hi, neutral_floor, expression_floor)) {
      lo = hi;
    }
    for (int it = 0; it < 60 && hi - lo > 1e-6 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (MeetsFloors(scores, labels, groups, num_samples, mid, neutral_floor, expression_floor)) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    beta = hi;
  }
  *temperature = static_cast<float>(1.0 / beta);
  return Status::Ok();
}

void ScaleExpressionReading(float temperature, ExpressionReadingTable* table) {
  for (int c = 0; c < C; ++c) {
    for (int f = 0; f < D; ++f) table->weight[c][f] /= temperature;
    table->bias[c] /= temperature;
  }
}

Status FitExpressionReading(const float* features, const int* labels, int num_samples,
                            const ReadingFitOptions& options, ExpressionReadingTable* out) {
  std::vector<int> count;
  MYOFACE_RETURN_IF_ERROR(CheckSamples(features, labels, num_samples, &count));
  switch (options.model) {
    case ReadingModel::kLda:
      return FitLda(features, labels, num_samples, count, options.shrinkage, out);
    case ReadingModel::kLogistic:
      return FitLogistic(features, labels, num_samples, options.l2, options.iterations, out);
  }
  return Status::Error(StatusCode::kInvalidArgument, "expression reading fit: unknown model");
}

}  // namespace myoface
