#include "eval_real_evaluator.h"

#include <algorithm>

#include "myoface/solver/expression_reading_fit.h"

namespace myoface::cli::eval_real {

Status Evaluator::Init(const Options& o) {
  MYOFACE_RETURN_IF_ERROR(myoface::cli::LoadCommandRig(o.rig, &loaded_));
  const myoface::Rig& rig = *loaded_.rig();
  arena_bytes_.resize(myoface::RigSolverBinding::ArenaBytes(rig));
  arena_ = std::make_unique<myoface::Arena>(arena_bytes_.data(), arena_bytes_.size());
  MYOFACE_RETURN_IF_ERROR(binding_.Init(rig, arena_.get()));
  config_.smoothing.enabled = false;  // every photo on its own
  config_.auto_neutral = false;       // photos, not video: the modes set the neutral
  o.solver.ApplyTo(&config_);
  if (o.intensity > 0.0f) config_.expression_intensity = o.intensity;
  config_.identity = !o.no_identity;
  config_.fitted_expression_reading = o.reading != "prototypes";
  // The expression-informed prior reads the reading, which is re-fitted here leave-one-
  // person-out: the first pass (features, neutrals, the reading) solves with the plain
  // prior, and each held-out person's photos are solved again by `informed_` with the
  // reading fitted without them (Resolve). `informed` keeps --expression-prior's rate
  // (applied above); the plain solver has the prior off.
  myoface::SolverConfig informed = config_;
  informed_on_ = o.reading == "fitted" && informed.expression_prior < 1.0f;
  config_.expression_prior = 1.0f;
  MYOFACE_RETURN_IF_ERROR(solver_.Init(binding_.model(), config_));
  if (informed_on_) MYOFACE_RETURN_IF_ERROR(informed_.Init(binding_.model(), informed));
  const myoface::SolverModel& m = binding_.model();
  for (int c = 0; c < kNumClasses; ++c) class_expression_[c] = rig.FindExpression(kClasses[c]);
  for (int k = 0; k < m.num_muscles; ++k) {
    rest_.push_back(std::max(m.lo[k], std::min(m.hi[k], 0.0f)));
    hi_.push_back(m.hi[k]);
    lo_.push_back(m.lo[k]);
  }
  fire_ = o.fire;
  return Status::Ok();
}

Status Evaluator::SetIntensity(float intensity) {
  config_.expression_intensity = intensity;
  return solver_.Init(binding_.model(), config_);
}

Status Evaluator::Resolve(const std::string& mode, const std::vector<Photo>& photos,
                          const std::string& held, const myoface::ExpressionReadingTable& table,
                          std::vector<PhotoResult>* results) {
  auto set = std::make_unique<myoface::ExpressionReadingSet>();
  int class_expression[myoface::kReadingClasses];
  for (int c = 0; c < myoface::kReadingClasses; ++c) {
    class_expression[c] = c == 0 ? -1 : class_expression_[c];
  }
  MYOFACE_RETURN_IF_ERROR(myoface::MakeExpressionReadingKey(model(), class_expression, &set->key));
  for (myoface::ExpressionReadingTable& t : set->table) t = table;
  MYOFACE_RETURN_IF_ERROR(informed_.SetExpressionReading(set.get()));
  const int M = model().num_muscles;
  for (size_t i = 0; i < photos.size(); ++i) {
    PhotoResult& r = (*results)[i];
    if (photos[i].subject != held || !r.solved) continue;
    if (r.calibration) {
      MYOFACE_RETURN_IF_ERROR(informed_.SetCalibration(*r.calibration));
    } else {
      informed_.ClearCalibration();
    }
    informed_.Reset();
    myoface::FaceState st;
    if (!informed_.Solve(photos[i].lm, &st).ok() || !st.valid) {
      return Status::Error(myoface::StatusCode::kInternal,
                           "%s: solved with the plain prior but not the informed one (%s)",
                           photos[i].file.c_str(), mode.c_str());
    }
    for (int m = 0; m < M; ++m) r.normalised[m] = Normalised(m, st.contraction[m]);
  }
  informed_.ClearCalibration();
  return informed_.SetExpressionReading(nullptr);
}

bool Evaluator::SolveOne(const Landmarks& lm, myoface::FaceState* st) {
  solver_.Reset();
  return solver_.Solve(lm, st).ok() && st->valid;
}

Status Evaluator::SetNeutral(const std::string& mode, const std::vector<Photo>& photos,
                             size_t photo) {
  solver_.ClearCalibration();
  if (mode == "single") return Status::Ok();
  std::vector<Landmarks> frames;
  for (size_t j = 0; j < photos.size(); ++j) {
    if (j == photo || photos[j].subject != photos[photo].subject) continue;
    if (mode == "calibrated" && photos[j].expression != "neutral") continue;
    frames.push_back(photos[j].lm);
  }
  if (frames.empty()) {
    return Status::Error(myoface::StatusCode::kInvalidArgument,
                         "%s: no other %sphoto of %s for the %s neutral",
                         photos[photo].file.c_str(), mode == "calibrated" ? "neutral " : "",
                         photos[photo].subject.c_str(), mode.c_str());
  }
  myoface::PersonCalibration cal;
  if (mode == "automatic") {
    MYOFACE_RETURN_IF_ERROR(
        solver_.EstimateNeutral(frames.data(), static_cast<int>(frames.size()), &cal));
  } else {
    MYOFACE_RETURN_IF_ERROR(
        solver_.CalibrateNeutral(frames.data(), static_cast<int>(frames.size()), &cal));
  }
  return solver_.SetCalibration(cal);
}

Status Evaluator::Run(const std::string& mode, const std::vector<Photo>& photos,
                      std::vector<PhotoResult>* out) {
  const int M = model().num_muscles;
  out->assign(photos.size(), PhotoResult());
  for (size_t i = 0; i < photos.size(); ++i) {
    MYOFACE_RETURN_IF_ERROR(SetNeutral(mode, photos, i));
    const int label = ClassIndex(photos[i].expression);
    PhotoResult& r = (*out)[i];
    myoface::FaceState st;
    if (!SolveOne(photos[i].lm, &st)) continue;
    r.solved = true;
    if (st.top_expression < 0) {
      r.predicted = 0;
    } else {
      for (int c = 1; c < kNumClasses; ++c) {
        if (class_expression_[c] == st.top_expression) r.predicted = c;
      }
    }
    float neutral_weight = 1.0f;
    for (int e = 0; e < st.num_expressions; ++e) neutral_weight -= st.expression_weight[e];
    const int e = class_expression_[label];
    r.label_weight = label == 0 || e < 0 ? neutral_weight : st.expression_weight[e];
    r.top_weight = st.top_expression < 0 ? neutral_weight : st.top_confidence;
    r.normalised.resize(M);
    for (int m = 0; m < M; ++m) r.normalised[m] = Normalised(m, st.contraction[m]);
    r.features.resize(solver_.ExpressionFeatures(nullptr, 0));
    solver_.ExpressionFeatures(r.features.data(), static_cast<int>(r.features.size()));
    if (solver_.calibration().has_neutral) {
      r.calibration = std::make_shared<myoface::PersonCalibration>(solver_.calibration());
    }
  }
  solver_.ClearCalibration();
  return Status::Ok();
}

std::vector<int> Evaluator::PrototypeMuscles(int c) const {
  std::vector<int> out;
  const int e = class_expression_[c];
  if (e < 0) return out;
  const float* v = rig().expression_contractions(e);
  for (int m = 0; m < model().num_muscles; ++m) {
    if (v[m] > rest_[m]) out.push_back(m);
  }
  return out;
}

}  // namespace myoface::cli::eval_real
