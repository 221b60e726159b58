#include "synthetic_face.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace myoface::test {
namespace {

// Jaw: pivot behind the ear line, rotation about +x (opening moves the chin down/back).
constexpr float kJawPivot[3] = {0.0f, 20.0f, -60.0f};
constexpr float kJawRadPerUnit = 25.0f * 3.14159265358979f / 180.0f;

void FacePoints(float* p) {
  auto set = [p](int k, float x, float y, float z) {
    p[3 * k] = x;
    p[3 * k + 1] = y;
    p[3 * k + 2] = z;
  };
  for (int i = 0; i <= 16; ++i) {  // jaw line, subject's right (image left) to left
    const float t = 3.14159265358979f * i / 16.0f;
    set(i, -70.0f * std::cos(t), 20.0f - 115.0f * std::sin(t), -40.0f + 50.0f * std::sin(t));
  }
  const float brow_x[5] = {-55, -45, -34, -23, -12}, brow_y[5] = {44, 50, 52, 51, 47};
  const float brow_z[5] = {0, 7, 11, 13, 14};
  for (int i = 0; i < 5; ++i) {
    set(17 + i, brow_x[i], brow_y[i], brow_z[i]);
    set(26 - i, -brow_x[i], brow_y[i], brow_z[i]);
  }
  set(27, 0, 35, 15);
  set(28, 0, 22, 22);
  set(29, 0, 10, 28);
  set(30, 0, 0, 34);
  set(31, -15, -8, 18);
  set(32, -8, -10, 22);
  set(33, 0, -12, 25);
  set(34, 8, -10, 22);
  set(35, 15, -8, 18);
  set(36, -45, 30, 0);
  set(37, -37, 34, 5);
  set(38, -27, 34, 5);
  set(39, -19, 30, 3);
  set(40, -27, 27, 5);
  set(41, -37, 27, 5);
  set(42, 19, 30, 3);
  set(43, 27, 34, 5);
  set(44, 37, 34, 5);
  set(45, 45, 30, 0);
  set(46, 37, 27, 5);
  set(47, 27, 27, 5);
  set(48, -25, -40, 10);
  set(49, -15, -34, 16);
  set(50, -6, -31, 19);
  set(51, 0, -32, 20);
  set(52, 6, -31, 19);
  set(53, 15, -34, 16);
  set(54, 25, -40, 10);
  set(55, 15, -47, 15);
  set(56, 6, -50, 17);
  set(57, 0, -51, 18);
  set(58, -6, -50, 17);
  set(59, -15, -47, 15);
  set(60, -21, -40, 12);
  set(61, -8, -37, 17);
  set(62, 0, -37, 18);
  set(63, 8, -37, 17);
  set(64, 21, -40, 12);
  set(65, 8, -43, 17);
  set(66, 0, -43, 18);
  set(67, -8, -43, 17);
}

bool IsRigid(int k) {
  return (k >= 27 && k <= 35) || k == 36 || k == 39 || k == 42 || k == 45 || k == 0 || k == 1 ||
         k == 15 || k == 16;
}

}  // namespace

SyntheticFace::SyntheticFace(uint32_t seed)
    : landmark_index_(kPoints),
      rigid_weight_(kPoints),
      neutral_(3 * kPoints),
      lo_(kMuscles),
      hi_(kMuscles),
      basis_(static_cast<size_t>(kLinearMuscles) * 3 * kPoints, 0.0f),
      jaw_weight_(kPoints, 0.0f) {
  FacePoints(neutral_.data());
  for (int k = 0; k < kPoints; ++k) {
    landmark_index_[k] = k;
    rigid_weight_[k] = IsRigid(k) ? 1.0f : 0.1f;
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  // Distinct non-rigid centre points, in a seeded random order.
  std::vector<int> centres;
  for (int k = 0; k < kPoints; ++k) {
    if (!IsRigid(k)) centres.push_back(k);
  }
  std::shuffle(centres.begin(), centres.end(), rng);
  for (int m = 0; m < kLinearMuscles; ++m) {
    const int centre = centres[m];
    float d[3] = {gauss(rng), gauss(rng), 0.3f * gauss(rng)};
    const float n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const float radius = 12.0f + 14.0f * unit(rng);
    const float amplitude = 8.0f + 6.0f * unit(rng);  // mm per unit contraction (a full smile
                                                      // moves a mouth corner ~10-15 mm)
    const float* c = &neutral_[3 * centre];
    for (int k = 0; k < kPoints; ++k) {
      if (IsRigid(k)) continue;
      const float* x = &neutral_[3 * k];
      const float r2 = (x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) +
                       (x[2] - c[2]) * (x[2] - c[2]);
      const float fall = std::exp(-r2 / (radius * radius));
      if (fall < 1e-2f) continue;  // compact support, like a muscle's fall-off zone
      for (int a = 0; a < 3; ++a) basis_[(m * kPoints + k) * 3 + a] = amplitude * fall * d[a] / n;
    }
    lo_[m] = 0.0f;
    hi_[m] = 1.0f;
  }
  // Two two-sided muscles (like a brow raiser/lowerer pair in one parameter).
  lo_[4] = -1.0f;
  lo_[9] = -0.5f;
  lo_[kJaw] = 0.0f;
  hi_[kJaw] = 1.0f;
  // Which muscles move each point (the evaluation skips the others).
  nonzero_.assign(kPoints, {});
  for (int k = 0; k < kPoints; ++k) {
    for (int m = 0; m < kLinearMuscles; ++m) {
      const float* d = &basis_[(m * kPoints + k) * 3];
      if (d[0] != 0.0f || d[1] != 0.0f || d[2] != 0.0f) nonzero_[k].push_back(m);
    }
  }
  for (int k = 4; k <= 12; ++k) jaw_weight_[k] = 1.0f - std::fabs(k - 8) / 6.0f;
  for (int k : {55, 56, 57, 58, 59, 65, 66, 67}) jaw_weight_[k] = 1.0f;
  for (int k : {48, 54, 60, 64}) jaw_weight_[k] = 0.5f;

  // Expressions: neutral, then 6 "basic" ones as sparse fixed combinations, and a blink.
  const int kExpr = 8;
  expression_c_.assign(kExpr * kMuscles, 0.0f);
  const int members[7][3] = {{0, 1, 2},    {3, 5, 6},    {7, 8, kJaw}, {10, 11, 12},
                             {13, 14, 15}, {16, 17, 18}, {20, 21, 22}};
  const float values[3] = {0.8f, 0.6f, 0.4f};
  for (int e = 1; e < kExpr; ++e) {
    for (int j = 0; j < 3; ++j) expression_c_[e * kMuscles + members[e - 1][j]] = values[j];
  }
  au_number_ = {1, 2, 4, 5, 6, 12, 26};
  au_from_muscle_.assign(au_number_.size() * kMuscles, 0.0f);
  for (int m = 0; m < kMuscles; ++m) au_from_muscle_[(m % au_number_.size()) * kMuscles + m] = 0.5f;

  model_.num_points = kPoints;
  model_.num_muscles = kMuscles;
  model_.landmark_index = landmark_index_.data();
  model_.rigid_weight = rigid_weight_.data();
  model_.neutral_xyz = neutral_.data();
  model_.lo = lo_.data();
  model_.hi = hi_.data();
  model_.evaluate_ctx = this;
  model_.evaluate = &SyntheticFace::EvaluateThunk;
  model_.num_expressions = kExpr;
  model_.expression_c = expression_c_.data();
  model_.neutral_expression = kNeutral;
  model_.num_action_units = static_cast<int>(au_number_.size());
  model_.au_number = au_number_.data();
  model_.au_from_muscle = au_from_muscle_.data();
  model_.eye_close_muscle_left = 23;
  model_.eye_close_muscle_right = 24;
  model_.jaw_open_muscle = kJaw;
}

void SyntheticFace::EvaluateThunk(const void* ctx, const float* c, float* xyz, float* jac) {
  static_cast<const SyntheticFace*>(ctx)->Evaluate(c, xyz, jac);
}

void SyntheticFace::Evaluate(const float* c, float* xyz, float* jac) const {
  const int M = kMuscles;
  for (int k = 0; k < kPoints; ++k) {
    float p[3] = {neutral_[3 * k], neutral_[3 * k + 1], neutral_[3 * k + 2]};
    for (int m : nonzero_[k]) {
      const float* d = &basis_[(m * kPoints + k) * 3];
      for (int a = 0; a < 3; ++a) p[a] += c[m] * d[a];
    }
    // Rotation kind, applied after the linear ones: about the x axis through the pivot.
    const float theta = c[kJaw] * kJawRadPerUnit * jaw_weight_[k];
    const float ct = std::cos(theta), st = std::sin(theta);
    const float ry = p[1] - kJawPivot[1], rz = p[2] - kJawPivot[2];
    const float out[3] = {p[0], kJawPivot[1] + ct * ry - st * rz, kJawPivot[2] + st * ry + ct * rz};
    for (int a = 0; a < 3; ++a) xyz[3 * k + a] = out[a];
    if (!jac) continue;
    for (int a = 0; a < 3; ++a) {
      for (int m = 0; m < kLinearMuscles; ++m) jac[(3 * k + a) * M + m] = 0.0f;
    }
    for (int m : nonzero_[k]) {
      const float* d = &basis_[(m * kPoints + k) * 3];
      jac[(3 * k + 0) * M + m] = d[0];
      jac[(3 * k + 1) * M + m] = ct * d[1] - st * d[2];
      jac[(3 * k + 2) * M + m] = st * d[1] + ct * d[2];
    }
    // d/dc of the rotation: (dtheta/dc) * axis x (X' - pivot), axis = +x.
    const float k_theta = kJawRadPerUnit * jaw_weight_[k];
    const float qy = out[1] - kJawPivot[1], qz = out[2] - kJawPivot[2];
    jac[(3 * k + 0) * M + kJaw] = 0.0f;
    jac[(3 * k + 1) * M + kJaw] = -k_theta * qz;
    jac[(3 * k + 2) * M + kJaw] = k_theta * qy;
  }
}

}  // namespace myoface::test
