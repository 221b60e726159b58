#pragma once
// Solves each labelled photo on its own in one neutral mode (single, automatic,
// calibrated; see cmd_eval_real.cpp) and keeps what the report and the reading's fit use.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "eval_real_options.h"
#include "eval_real_photos.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"
#include "myoface/solver/expression_reading.h"
#include "rig_loading.h"

namespace myoface::cli::eval_real {

/// One photo's reading in one mode.
struct PhotoResult {
  bool solved = false;
  int predicted = kNumClasses;    // class index, kNumClasses = other
  float label_weight = 0.0f;      // weight of the labelled expression (neutral: 1 - sum)
  float top_weight = 0.0f;        // weight of the class read
  std::vector<float> normalised;  // per muscle, fraction of the range from rest
  std::vector<float> features;    // ContractionSolver::ExpressionFeatures
  // The neutral the photo was solved with (null: the rig's), for the informed re-solve.
  std::shared_ptr<const myoface::PersonCalibration> calibration;
};

/// The rig, its solvers and the muscles' ranges; solves photos in a neutral mode.
class Evaluator {
 public:
  /// Loads the rig (--rig) and sets up the solvers from the options.
  Status Init(const Options& o);

  /// Re-initialises the solver with another expression intensity.
  Status SetIntensity(float intensity);

  /// Whether the held-out people's photos are solved again with the informed prior.
  bool informed_on() const { return informed_on_; }

  /// Solves `held`'s photos again in `mode` with the expression-informed prior reading
  /// `table` (the reading fitted without them), with the neutral of the first pass; the
  /// contractions replace the first pass's, the reading (of the plain solve) stays.
  Status Resolve(const std::string& mode, const std::vector<Photo>& photos, const std::string& held,
                 const myoface::ExpressionReadingTable& table, std::vector<PhotoResult>* results);
  float intensity() const { return config_.expression_intensity; }

  const myoface::Rig& rig() const { return *loaded_.rig(); }
  const myoface::SolverModel& model() const { return binding_.model(); }

  float Normalised(int m, float c) const {
    return std::max(0.0f, std::min(1.0f, (c - rest_[m]) / (hi_[m] - rest_[m])));
  }

  /// (c - rest) over the side of the range c is on: -1 .. 1.
  float SignedNormalised(int m, float c) const {
    const float side = c >= rest_[m] ? hi_[m] - rest_[m] : rest_[m] - lo_[m];
    return side > 0.0f ? (c - rest_[m]) / side : 0.0f;
  }

  /// Solves one photo cold with the solver's current calibration.
  bool SolveOne(const Landmarks& lm, myoface::FaceState* st);

  /// Sets the neutral for `photo` in `mode` from the other photos of the same person.
  Status SetNeutral(const std::string& mode, const std::vector<Photo>& photos, size_t photo);

  /// Solves every photo in `mode`, each with its neutral from the others (SetNeutral).
  Status Run(const std::string& mode, const std::vector<Photo>& photos,
             std::vector<PhotoResult>* out);

  /// The prototype muscles of class c (non-zero, on the side of the range away from rest).
  std::vector<int> PrototypeMuscles(int c) const;

  float fire() const { return fire_; }

 private:
  myoface::rigc::LoadedRig loaded_;
  std::vector<uint8_t> arena_bytes_;
  std::unique_ptr<myoface::Arena> arena_;
  myoface::RigSolverBinding binding_;
  myoface::SolverConfig config_;
  myoface::ContractionSolver solver_;
  myoface::ContractionSolver informed_;
  bool informed_on_ = false;
  int class_expression_[kNumClasses] = {};
  std::vector<float> rest_, hi_, lo_;
  float fire_ = 0.1f;
};

}  // namespace myoface::cli::eval_real
