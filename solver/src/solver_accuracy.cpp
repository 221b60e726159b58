#include "myoface/solver/solver_accuracy.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "myoface/core/math_constants.h"
#include "myoface/solver/contraction_solver.h"

namespace myoface {

Status EvaluateSolverAccuracy(const SolverModel& model, const SolverConfig& solver_config,
                              const AccuracyEvalConfig& eval, AccuracyResult* result) {
  if (!result) return Status::Error(StatusCode::kInvalidArgument, "accuracy eval: null result");
  if (eval.draws < 1 || !(eval.noise_px >= 0.0f) || !(eval.face_width_px > 0.0f)) {
    return Status::Error(
        StatusCode::kInvalidArgument,
        "accuracy eval: draws = %d (>= 1), noise = %g (>= 0), face width = %g (> 0)", eval.draws,
        static_cast<double>(eval.noise_px), static_cast<double>(eval.face_width_px));
  }
  SolverConfig config = solver_config;
  config.smoothing.enabled = false;
  auto solver = std::make_unique<ContractionSolver>();
  MYOFACE_RETURN_IF_ERROR(solver->Init(model, config));
  const int L = model.num_points, M = model.num_muscles;

  // Scale so that the neutral's mapped points span face_width_px horizontally.
  float xmin = 1e30f, xmax = -1e30f;
  for (int k = 0; k < L; ++k) {
    if (model.landmark_index[k] < 0) continue;
    xmin = std::min(xmin, model.neutral_xyz[3 * k]);
    xmax = std::max(xmax, model.neutral_xyz[3 * k]);
  }
  if (!(xmax > xmin))
    return Status::Error(StatusCode::kInvalidArgument, "accuracy eval: model has zero width");
  const float scale = eval.face_width_px / (xmax - xmin);

  if (eval.calibrated) {
    // The rig's neutral, frontal, noise-free, at the draws' scale and position.
    std::vector<float> rest(M), xyz0(3 * L);
    for (int m = 0; m < M; ++m) rest[m] = std::max(model.lo[m], std::min(model.hi[m], 0.0f));
    model.evaluate(model.evaluate_ctx, rest.data(), xyz0.data(), nullptr);
    auto neutral = std::make_unique<Landmarks>();
    neutral->count = config.landmark_count;
    neutral->success = true;
    for (int i = 0; i < config.landmark_count; ++i) {
      neutral->x_px[i] = NAN;
      neutral->y_px[i] = NAN;
      neutral->confidence[i] = 0.0f;
    }
    for (int k = 0; k < L; ++k) {
      const int li = model.landmark_index[k];
      if (li < 0) continue;
      neutral->x_px[li] = 320.0f + scale * xyz0[3 * k];
      neutral->y_px[li] = 240.0f - scale * xyz0[3 * k + 1];
      neutral->confidence[li] = 1.0f;
    }
    auto cal = std::make_unique<PersonCalibration>();
    MYOFACE_RETURN_IF_ERROR(solver->CalibrateNeutral(neutral.get(), 1, cal.get()));
    MYOFACE_RETURN_IF_ERROR(solver->SetCalibration(*cal));
  }
  std::mt19937 rng(eval.seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  std::vector<float> c_true(M), xyz(3 * L), true_u(L), true_v(L);
  auto landmarks = std::make_unique<Landmarks>();
  auto state = std::make_unique<FaceState>();
  const Eigen::Matrix3f frontal = Eigen::Vector3f(1.0f, -1.0f, -1.0f).asDiagonal();
  AccuracyResult r;
  int ok_draws = 0;
  for (int d = 0; d < eval.draws; ++d) {
    for (int m = 0; m < M; ++m) {
      const float rest = std::max(model.lo[m], std::min(model.hi[m], 0.0f));
      const bool active = unit(rng) < eval.active_probability;
      // Towards whichever bound is farther from rest (both for two-sided ranges).
      const float far = (model.hi[m] - rest >= rest - model.lo[m]) ? model.hi[m] : model.lo[m];
      const float pick = unit(rng);
      c_true[m] = active ? rest + pick * (far - rest) : rest;
    }
    float yaw = 0, pitch = 0, roll = 0;
    const float ry = unit(rng), rp = unit(rng), rr = unit(rng);
    if (!eval.frontal) {
      yaw = (2 * ry - 1) * eval.yaw_max_deg * kDegToRadF;
      pitch = (2 * rp - 1) * eval.pitch_max_deg * kDegToRadF;
      roll = (2 * rr - 1) * eval.roll_max_deg * kDegToRadF;
    }
    const Eigen::Matrix3f R_true = frontal * (Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitY()) *
                                              Eigen::AngleAxisf(pitch, Eigen::Vector3f::UnitX()) *
                                              Eigen::AngleAxisf(roll, Eigen::Vector3f::UnitZ()))
                                                 .toRotationMatrix();
    const Eigen::Vector2f t(320.0f, 240.0f);
    model.evaluate(model.evaluate_ctx, c_true.data(), xyz.data(), nullptr);
    *landmarks = Landmarks();
    landmarks->count = config.landmark_count;
    landmarks->success = true;
    landmarks->frame = static_cast<uint64_t>(d);
    // Video: 30 fps, well within the solver's hold time, so each frame is warm-started.
    landmarks->time_s = eval.video ? d / 30.0 : d;
    for (int i = 0; i < config.landmark_count; ++i) {
      landmarks->x_px[i] = NAN;
      landmarks->y_px[i] = NAN;
      landmarks->confidence[i] = 0.0f;
    }
    for (int k = 0; k < L; ++k) {
      const Eigen::Vector3f Y =
          R_true * Eigen::Vector3f(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
      true_u[k] = scale * Y.x() + t.x();
      true_v[k] = scale * Y.y() + t.y();
      const int li = model.landmark_index[k];
      if (li < 0) continue;
      landmarks->x_px[li] = true_u[k] + eval.noise_px * noise(rng);
      landmarks->y_px[li] = true_v[k] + eval.noise_px * noise(rng);
      landmarks->confidence[li] = 1.0f;
    }
    if (!eval.video) solver->Reset();
    MYOFACE_RETURN_IF_ERROR(solver->Solve(*landmarks, state.get()));
    if (!state->valid) {
      ++r.invalid;
      continue;
    }
    ++ok_draws;
    double err = 0.0;
    for (int m = 0; m < M; ++m) {
      const double e = std::fabs(state->contraction[m] - c_true[m]) / (model.hi[m] - model.lo[m]);
      err += e;
      r.contraction_max = std::max(r.contraction_max, e);
      const float rest = std::max(model.lo[m], std::min(model.hi[m], 0.0f));
      if (c_true[m] != rest) {
        r.muscle_mae_active[m] += e;
        ++r.muscle_active_draws[m];
      } else {
        r.muscle_mae_rest[m] += e;
      }
    }
    r.contraction_mae += err / M;
    const float* q = state->pose.quat_wxyz;
    const Eigen::Quaternionf q_est(q[0], q[1], q[2], q[3]);
    const Eigen::Quaternionf q_true(R_true);
    const double angle = q_est.angularDistance(q_true) / kDegToRadF;
    r.pose_error_deg += angle;
    r.pose_error_max_deg = std::max(r.pose_error_max_deg, angle);
    r.residual_px += state->residual_px;
    // Reprojection of the fitted face against the true (noise-free) landmarks.
    model.evaluate(model.evaluate_ctx, state->contraction, xyz.data(), nullptr);
    const PersonCalibration& cal = solver->calibration();
    const Eigen::Matrix3f R_est = q_est.normalized().toRotationMatrix();
    double sum = 0.0;
    int n = 0;
    for (int k = 0; k < L; ++k) {
      if (model.landmark_index[k] < 0) continue;
      Eigen::Vector3f X(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
      if (cal.has_neutral) X += Eigen::Vector3f(cal.neutral_offset + 3 * k);
      const Eigen::Vector3f Y = R_est * X;
      const double du = state->pose.scale * Y.x() + state->pose.tx_px - true_u[k];
      const double dv = state->pose.scale * Y.y() + state->pose.ty_px - true_v[k];
      sum += du * du + dv * dv;
      ++n;
    }
    r.reprojection_px += n > 0 ? std::sqrt(sum / n) : 0.0;
  }
  r.draws = eval.draws;
  if (ok_draws > 0) {
    r.contraction_mae /= ok_draws;
    r.pose_error_deg /= ok_draws;
    r.residual_px /= ok_draws;
    r.reprojection_px /= ok_draws;
    for (int m = 0; m < M; ++m) {
      const int active = r.muscle_active_draws[m], at_rest = ok_draws - active;
      if (active > 0) r.muscle_mae_active[m] /= active;
      if (at_rest > 0) r.muscle_mae_rest[m] /= at_rest;
    }
  }
  *result = r;
  return Status::Ok();
}

}  // namespace myoface
