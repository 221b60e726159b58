#pragma once
// The six cases every receiver test decodes (frontal and centred, 20 deg yaw, 20 deg
// pitch, left eye closed, jaw open, gaze to the left), posed on the default rig: its
// deformed 68 points, their projection as landmarks, and a FaceState in the solver's
// conventions (docs/solver.md). Test-only.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/rigc/rig_file.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/stream_frame.h"

namespace myoface::sinks::test {

enum class Case { kFrontal, kYaw20, kPitch20, kBlinkLeft, kJawOpen, kGazeLeft };

class ReceiverScene {
 public:
  static constexpr int kWidth = 640,
                       kHeight = 640;    // square: OpenSeeFace's principal point is the centre
  static constexpr float kScale = 3.0f;  // pixels per mm

  bool Load() {
    const std::string path = std::string(MYOFACE_SOURCE_DIR) + "/models/default/rig.json";
    Status st = rigc::LoadRigFile(path, &loaded_);
    if (!st.ok()) {
      ADD_FAILURE() << st.message();
      return false;
    }
    const Rig& rig = *loaded_.rig();
    for (int m = 0; m < rig.num_muscles(); ++m) {
      muscle_names_.push_back(rig.muscle(m).name);
      lo_.push_back(rig.muscle(m).range_lo);
      hi_.push_back(rig.muscle(m).range_hi);
    }
    for (int e = 0; e < rig.num_expressions(); ++e)
      expression_names_.push_back(rig.expression(e).name);
    ibug_.assign(68, -1);
    for (int k = 0; k < rig.num_feature_points(); ++k) {
      const int i = rig.feature_point(k).ibug;
      if (i >= 0 && i < 68) ibug_[i] = static_cast<int>(rig.feature_point(k).vertex);
    }
    arena_bytes_.resize(Deformer::ArenaBytes(rig));
    arena_ = std::make_unique<Arena>(arena_bytes_.data(), arena_bytes_.size());
    return deformer_.Init(rig, arena_.get()).ok();
  }

  StreamNames names() const {
    StreamNames n;
    n.rig_name = "default";
    n.num_muscles = static_cast<int>(muscle_names_.size());
    n.muscle_names = muscle_names_.data();
    n.num_expressions = static_cast<int>(expression_names_.size());
    n.expression_names = expression_names_.data();
    n.muscle_range_lo = lo_.data();
    n.muscle_range_hi = hi_.data();
    return n;
  }

  /// Poses case `c`; the frame points into this object (valid until the next Pose).
  StreamFrame Pose(Case c, double time_s = 1.0) {
    const Rig& rig = *loaded_.rig();
    std::vector<float> con(static_cast<size_t>(rig.num_muscles()), 0.0f);
    float yaw = 0, pitch = 0;
    state_ = FaceState{};
    if (c == Case::kYaw20) yaw = 20;
    if (c == Case::kPitch20) pitch = 20;
    if (c == Case::kBlinkLeft) con[static_cast<size_t>(rig.FindMuscle("blink_L"))] = 1.0f;
    if (c == Case::kJawOpen) con[static_cast<size_t>(rig.FindMuscle("jaw"))] = 1.0f;
    std::vector<float> xyz(static_cast<size_t>(rig.num_vertices()) * 3);
    EXPECT_TRUE(deformer_.Deform(con.data(), xyz.data()).ok());
    for (int k = 0; k < 68; ++k) {
      for (int a = 0; a < 3; ++a) points3d_[k * 3 + a] = xyz[static_cast<size_t>(ibug_[k]) * 3 + a];
    }
    state_.frame = 1;
    state_.time_s = time_s;
    state_.valid = true;
    state_.num_muscles = rig.num_muscles();
    for (int m = 0; m < rig.num_muscles(); ++m) state_.contraction[m] = con[static_cast<size_t>(m)];
    state_.num_expressions = rig.num_expressions();
    state_.eye_closure_left = c == Case::kBlinkLeft ? 1.0f : 0.0f;
    state_.jaw_open = c == Case::kJawOpen ? 1.0f : 0.0f;
    if (c == Case::kGazeLeft) {
      for (EyeState* e : {&state_.eye_left, &state_.eye_right}) {
        e->gaze_valid = true;
        e->gaze_yaw_deg = 20;  // + = towards the subject's left
      }
    }
    // R = F * Ry(yaw) * Rx(pitch), F = diag(1, -1, -1): the solver's convention.
    const double y = yaw * M_PI / 180, p = pitch * M_PI / 180;
    const double ry[9] = {std::cos(y), 0, std::sin(y), 0, 1, 0, -std::sin(y), 0, std::cos(y)};
    const double rx[9] = {1, 0, 0, 0, std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p)};
    double h[9], r[9];
    Mul(ry, rx, h);
    for (int i = 0; i < 9; ++i) r[i] = h[i] * (i < 3 ? 1 : -1);
    for (int i = 0; i < 9; ++i) rot_[i] = r[i];
    MatToQuat(r, state_.pose.quat_wxyz);
    state_.pose.yaw_deg = yaw;
    state_.pose.pitch_deg = pitch;
    state_.pose.scale = kScale;
    // The nose tip at the image centre.
    const float* nose = &points3d_[30 * 3];
    state_.pose.tx_px =
        kWidth / 2.0f -
        kScale * static_cast<float>(r[0] * nose[0] + r[1] * nose[1] + r[2] * nose[2]);
    state_.pose.ty_px =
        kHeight / 2.0f -
        kScale * static_cast<float>(r[3] * nose[0] + r[4] * nose[1] + r[5] * nose[2]);
    lm_ = Landmarks{};
    lm_.count = 68;
    lm_.success = true;
    lm_.image_width = kWidth;
    lm_.image_height = kHeight;
    for (int k = 0; k < 68; ++k) {
      const float* q = &points3d_[k * 3];
      lm_.x_px[k] =
          state_.pose.tx_px + kScale * static_cast<float>(r[0] * q[0] + r[1] * q[1] + r[2] * q[2]);
      lm_.y_px[k] =
          state_.pose.ty_px + kScale * static_cast<float>(r[3] * q[0] + r[4] * q[1] + r[5] * q[2]);
      lm_.confidence[k] = 1.0f;
    }
    StreamFrame f;
    f.state = &state_;
    f.landmarks = &lm_;
    f.points3d_model = points3d_;
    f.unix_time_s = 0;
    return f;
  }

  FaceState& state() { return state_; }
  const float* points3d() const { return points3d_; }

 private:
  static void Mul(const double a[9], const double b[9], double o[9]) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        o[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
  }
  static void MatToQuat(const double m[9], float q[4]) {
    // Shepperd's method, (w, x, y, z).
    const double tr = m[0] + m[4] + m[8];
    double w, x, y, z;
    if (tr > 0) {
      const double s = std::sqrt(tr + 1.0) * 2;
      w = 0.25 * s, x = (m[7] - m[5]) / s, y = (m[2] - m[6]) / s, z = (m[3] - m[1]) / s;
    } else if (m[0] > m[4] && m[0] > m[8]) {
      const double s = std::sqrt(1.0 + m[0] - m[4] - m[8]) * 2;
      w = (m[7] - m[5]) / s, x = 0.25 * s, y = (m[1] + m[3]) / s, z = (m[2] + m[6]) / s;
    } else if (m[4] > m[8]) {
      const double s = std::sqrt(1.0 + m[4] - m[0] - m[8]) * 2;
      w = (m[2] - m[6]) / s, x = (m[1] + m[3]) / s, y = 0.25 * s, z = (m[5] + m[7]) / s;
    } else {
      const double s = std::sqrt(1.0 + m[8] - m[0] - m[4]) * 2;
      w = (m[3] - m[1]) / s, x = (m[2] + m[6]) / s, y = (m[5] + m[7]) / s, z = 0.25 * s;
    }
    q[0] = static_cast<float>(w), q[1] = static_cast<float>(x), q[2] = static_cast<float>(y),
    q[3] = static_cast<float>(z);
  }

  rigc::LoadedRig loaded_;
  std::vector<const char*> muscle_names_, expression_names_;
  std::vector<float> lo_, hi_;
  std::vector<int> ibug_;
  std::vector<unsigned char> arena_bytes_;
  std::unique_ptr<Arena> arena_;
  Deformer deformer_;
  FaceState state_;
  Landmarks lm_;
  float points3d_[68 * 3] = {};
  double rot_[9] = {};
};

}  // namespace myoface::sinks::test
