#pragma once
// Expression reading: the seven expression weights of a frame from how the face's inner
// landmarks (brows, eyes, nose, mouth; iBUG 17..67) moved away from the neutral in use,
// measured in model space at the solved pose (so scale-, translation- and
// rotation-normalised). A linear classifier (multinomial logistic regression) fitted
// offline on real posed expressions, one table per kind of neutral (the rig's own, an
// automatic one, a calibrated one), its weights compiled in (default_expression_reading.cpp,
// written by `myoface eval-real --write-reading`). The weights are the classifier's
// probabilities: they sum to 1 with the neutral's, so the neutral weight is 1 - sum as
// before. Reading a frame is 7 dot products over fixed arrays: no allocation. The fit
// itself (offline, host only) is expression_reading_fit.h, in myoface_solver_host.
//
// The tables were fitted on one rig's geometry (model units, feature points); a rig they
// do not match (ExpressionReadingMatches) keeps the prototype fit (expression_fit.h).
#include "myoface/core/limits.h"
#include "myoface/solver/solver_model.h"

namespace myoface {

/// The classes, in table order: neutral first.
constexpr int kReadingClasses = 7;
extern const char* const kReadingClassNames[kReadingClasses];

/// Feature points whose displacement is read: iBUG 17..67.
constexpr int kReadingFirstLandmark = 17;
constexpr int kReadingLastLandmark = 67;
constexpr int kReadingPoints = kReadingLastLandmark - kReadingFirstLandmark + 1;
/// Features: model x and y displacement of each reading point.
constexpr int kReadingFeatures = 2 * kReadingPoints;

/// Which neutral the displacements are measured from; one table each.
enum class ReadingNeutral : int { kModel = 0, kAutomatic = 1, kCalibrated = 2 };
constexpr int kReadingNeutrals = 3;

/// One fitted reading: score_c = bias[c] + sum_f weight[c][f] * feature[f].
struct ExpressionReadingTable {
  float weight[kReadingClasses][kReadingFeatures] = {};
  float bias[kReadingClasses] = {};
};

/// What a set of tables was fitted for: the rig's reading points (neutral x, y, model
/// units) and the non-neutral classes' prototype contractions (to find them in the rig).
struct ExpressionReadingKey {
  int num_muscles = 0;
  float neutral_xy[kReadingFeatures] = {};
  float prototype[kReadingClasses][kMaxMuscles] = {};  // row 0 (neutral) unused
};

/// The compiled-in reading: the key and one table per ReadingNeutral.
struct ExpressionReadingSet {
  ExpressionReadingKey key;
  ExpressionReadingTable table[kReadingNeutrals];
};

/// The default rig's reading (default_expression_reading.cpp).
const ExpressionReadingSet& DefaultExpressionReading();

/// For each feature point k of `model`, its reading slot (landmark_index - 17 for
/// landmarks 17..67) or -1. True when every one of the 51 slots has a point.
bool ReadingSlots(const SolverModel& model, int* slot_of_point);

/// True when `key` was made from `model`'s geometry (within 1e-3 model units) and every
/// non-neutral class's prototype is one of the model's expressions; then
/// class_expression[c] is that expression's index (-1 for neutral).
bool ExpressionReadingMatches(const ExpressionReadingKey& key, const SolverModel& model,
                              int* class_expression);

/// The classes' scores: bias[c] + weight[c] . features (-inf when not finite).
void ScoreExpression(const ExpressionReadingTable& table, const float* features, float* score);
/// The classes' weights from their scores (softmax), summing to 1; all neutral when no
/// score is finite.
void ExpressionWeights(const float* score, float* class_weight);
/// ScoreExpression then ExpressionWeights.
void ReadExpression(const ExpressionReadingTable& table, const float* features,
                    float* class_weight);

}  // namespace myoface
