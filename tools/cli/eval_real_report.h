#pragma once
// What one mode measured over the real photos (synthetic people are never counted), and
// its tables: as text (PrintMode) or as JSON (ModeJson).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval_real_evaluator.h"
#include "eval_real_photos.h"

namespace myoface::cli::eval_real {

using Json = nlohmann::ordered_json;

/// What one mode measured.
struct ModeResult {
  std::string mode;
  int photos = 0, correct = 0, neutral_photos = 0, neutral_correct = 0, unsolved = 0;
  int confusion[kNumClasses][kNumClasses + 1] = {};         // [label][prediction], last = other
  std::vector<float> true_weight[kNumClasses];              // the labelled expression's weight
  std::vector<float> right_weight[kNumClasses];             // its weight where read right
  std::vector<std::vector<float>> normalised[kNumClasses];  // per photo, per muscle
};

/// The mode's figures from each photo's reading (results[i] is photos[i]'s).
ModeResult Aggregate(const std::string& mode, const std::vector<Photo>& photos,
                     const std::vector<PhotoResult>& results);

/// The mode's tables on stdout.
void PrintMode(const Evaluator& ev, const ModeResult& r);

/// The same as JSON.
Json ModeJson(const Evaluator& ev, const ModeResult& r);

}  // namespace myoface::cli::eval_real
