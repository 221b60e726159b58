#pragma once
// Fitting an expression reading (expression_reading.h), offline on the host: the key of a
// rig, the shrinkage-LDA and logistic fits of a table, and the temperature that calibrates
// its weights. `myoface eval-real --write-reading` fits the compiled-in tables with these;
// the board only reads them. In myoface_solver_host (myoface::solver_host), not in the
// board's myoface_solver: they allocate (std::vector, Eigen's dynamic matrices) and are
// most of the reading's code.
#include "myoface/core/status.h"
#include "myoface/solver/expression_reading.h"
#include "myoface/solver/solver_model.h"

namespace myoface {

/// The key of `model` (fails when ReadingSlots does not cover every slot, or the rig does
/// not name an expression prototype per class: `class_expression[c]` = rig expression
/// index of class c, -1 for neutral).
Status MakeExpressionReadingKey(const SolverModel& model, const int* class_expression,
                                ExpressionReadingKey* out);

/// How a table is fitted.
enum class ReadingModel : int {
  /// Multinomial logistic regression on standardised features, L2 penalty `l2` on the
  /// weights (not the biases), fitted to convergence (accelerated gradient descent).
  kLogistic = 0,
  /// Shrinkage LDA: features standardised by their pooled within-class spread, covariance
  /// (1 - shrinkage) S + shrinkage * mean(diag S) I, equal class priors.
  kLda = 1,
};

/// Short fixed name of a model ("logistic", "lda").
const char* ReadingModelName(ReadingModel model);

struct ReadingFitOptions {
  ReadingModel model = ReadingModel::kLogistic;
  float l2 = 0.01f;        ///< kLogistic: penalty (l2 / 2) * |W|^2 on the mean cross-entropy.
  int iterations = 3000;   ///< kLogistic: most gradient steps (stops earlier once converged).
  float shrinkage = 0.5f;  ///< kLda: in (0, 1].
};

/// The temperature T that calibrates a fitted reading's weights: the T > 0 minimising the
/// mean cross-entropy -log softmax(score_i / T)[label_i] over held-out samples (offline).
/// scores[i * kReadingClasses + c]; the loss is convex in 1/T, minimised over 1/T in
/// [0.01, 20] (T in [0.05, 100]) by golden-section search. Non-finite scores count as
/// -inf (weight 0); a sample whose labelled score is not finite is skipped.
///
/// With floors (> 0) — the median neutral weight of the neutral samples >=
/// `neutral_floor`, and per expression the median weight of its samples read right >=
/// `expression_floor` — the
/// cross-entropy is minimised subject to them: the top class's weight only grows as T
/// falls and the loss is convex in 1/T, so that is the largest T <= the unconstrained
/// one meeting both floors (bisection on 1/T; 0.05 if none does). With `groups` (a group
/// id per sample, e.g. the person) the neutral floor holds per group instead of pooled:
/// the median neutral weight of each group's neutral samples, over the groups most of
/// whose neutral samples are read neutral (the others' neutral weight falls with T).
Status FitReadingTemperature(const float* scores, const int* labels, int num_samples,
                             float* temperature, float neutral_floor = 0.0f,
                             float expression_floor = 0.0f, const int* groups = nullptr);

/// Divides a table's weights and biases by `temperature` (> 0): its weights become
/// softmax(score / temperature).
void ScaleExpressionReading(float temperature, ExpressionReadingTable* table);

/// Fits a table (offline; allocates). features[i * kReadingFeatures + f], labels[i] in
/// 0..6; every class needs a sample.
Status FitExpressionReading(const float* features, const int* labels, int num_samples,
                            const ReadingFitOptions& options, ExpressionReadingTable* out);

}  // namespace myoface
