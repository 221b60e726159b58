#include "myoface/solver/expression_reading.h"

#include <algorithm>
#include <cmath>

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

void ScoreExpression(const ExpressionReadingTable& table, const float* features, float* score) {
  for (int c = 0; c < kReadingClasses; ++c) {
    float v = table.bias[c];
    for (int f = 0; f < kReadingFeatures; ++f) v += table.weight[c][f] * features[f];
    score[c] = std::isfinite(v) ? v : -INFINITY;
  }
}

void ExpressionWeights(const float* score, float* class_weight) {
  float best = -INFINITY;
  for (int c = 0; c < kReadingClasses; ++c) {
    if (std::isfinite(score[c])) best = std::max(best, score[c]);
  }
  if (!std::isfinite(best)) {
    // Nothing readable (non-finite features): all neutral.
    for (int c = 0; c < kReadingClasses; ++c) class_weight[c] = c == 0 ? 1.0f : 0.0f;
    return;
  }
  float sum = 0.0f;
  for (int c = 0; c < kReadingClasses; ++c) {
    class_weight[c] = std::isfinite(score[c]) ? std::exp(score[c] - best) : 0.0f;
    sum += class_weight[c];
  }
  for (int c = 0; c < kReadingClasses; ++c) class_weight[c] /= sum;
}

void ReadExpression(const ExpressionReadingTable& table, const float* features,
                    float* class_weight) {
  float score[kReadingClasses];
  ScoreExpression(table, features, score);
  ExpressionWeights(score, class_weight);
}

}  // namespace myoface
