#include "myoface/solver/eye_estimator.h"

#include <algorithm>
#include <cmath>
#include "myoface/core/ibug68.h"
#include "myoface/core/math_constants.h"

namespace myoface {
namespace {

// iBUG-68 eye contours, [0] the subject's left eye (42-47), [1] the right (36-41):
// the two corners, then the upper lid points paired with the lower ones below them.
struct EyePoints {
  int inner, outer, upper[2], lower[2];
};
constexpr EyePoints kEyePoints[2] = {{42, 45, {43, 44}, {47, 46}}, {39, 36, {38, 37}, {40, 41}}};
static_assert(kIbugEyeLeft.contains(kEyePoints[0].inner) &&
                  kIbugEyeLeft.contains(kEyePoints[0].lower[0]) &&
                  kIbugEyeRight.contains(kEyePoints[1].outer) &&
                  kIbugEyeRight.contains(kEyePoints[1].lower[1]),
              "kEyePoints: [0] is the left eye, [1] the right");

// Feature point of `model` driven by iBUG landmark `ibug`, or -1.
int FindPoint(const SolverModel& model, int ibug) {
  for (int k = 0; k < model.num_points; ++k) {
    if (model.landmark_index[k] == ibug) return k;
  }
  return -1;
}

// Lid gap over eye width of six points in the face's plane (model x to the subject's left,
// y up): the corner axis e, and per lid pair the upper point's height above the lower one
// across e. 0 when the lids touch (or cross).
float Aperture(const float q[6][2]) {
  const float ex = q[1][0] - q[0][0], ey = q[1][1] - q[0][1];
  const float width = std::sqrt(ex * ex + ey * ey);
  if (!(width > 0.0f)) return 0.0f;
  // Normal to the corner axis, pointing up (+y).
  float nx = -ey / width, ny = ex / width;
  if (ny < 0.0f) {
    nx = -nx;
    ny = -ny;
  }
  float gap = 0.0f;
  for (int p = 0; p < 2; ++p) {
    gap += (q[2 + p][0] - q[4 + p][0]) * nx + (q[2 + p][1] - q[4 + p][1]) * ny;
  }
  return std::max(0.0f, 0.5f * gap / width);
}

float Blend(float dt, float tau) { return tau > 0.0f ? 1.0f - std::exp(-dt / tau) : 1.0f; }

}  // namespace

Status EyeEstimator::Init(const SolverModel& model, const EyeConfig& config) {
  if (!(config.gaze_min_openness >= 0.0f && config.gaze_min_openness <= 1.0f) ||
      !(config.open_rise_s >= 0.0f) || !(config.open_fall_s >= 0.0f) ||
      !(config.open_fall_warm_up_s >= 0.0f) || !(config.warm_up_s >= 0.0f) ||
      !(config.closed_fraction >= 0.0f && config.closed_fraction < 1.0f) ||
      !(config.closed_rise_s >= 0.0f) || !(config.eyeball_radius_of_width > 0.0f)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "eye config: gaze_min_openness and closed_fraction in [0, 1), time "
                         "constants >= 0, eyeball_radius_of_width > 0");
  }
  config_ = config;
  const int pupil[2] = {model.pupil_point_left, model.pupil_point_right};
  for (int e = 0; e < 2; ++e) {
    Eye& eye = eyes_[e];
    eye = Eye();
    const EyePoints& ip = kEyePoints[e];
    eye.inner = ip.inner;
    eye.outer = ip.outer;
    const int ibug[6] = {ip.inner, ip.outer, ip.upper[0], ip.upper[1], ip.lower[0], ip.lower[1]};
    float q[6][2], mid[3] = {};
    bool all = model.landmark_index != nullptr && model.neutral_xyz != nullptr;
    for (int i = 0; i < 6 && all; ++i) {
      const int k = FindPoint(model, ibug[i]);
      all = k >= 0;
      if (!all) break;
      q[i][0] = model.neutral_xyz[3 * k];
      q[i][1] = model.neutral_xyz[3 * k + 1];
      if (i < 2) {
        for (int a = 0; a < 3; ++a) mid[a] += 0.5f * model.neutral_xyz[3 * k + a];
      }
    }
    for (int p = 0; p < 2; ++p) {
      eye.upper[p] = ip.upper[p];
      eye.lower[p] = ip.lower[p];
    }
    if (!all) continue;
    const float width = std::hypot(q[1][0] - q[0][0], q[1][1] - q[0][1]);
    if (!(width > 0.0f)) continue;
    eye.usable = true;
    eye.model_aperture = Aperture(q);
    eye.radius = config.eyeball_radius_of_width * width;
    // Eyeball centre: one radius behind the pupil point at rest, else behind the corners'
    // midpoint (the corners lie about on the eyeball's front, as the rig's lids do).
    const int k = pupil[e];
    for (int a = 0; a < 3; ++a) {
      const float front = k >= 0 ? model.neutral_xyz[3 * k + a] : mid[a];
      eye.centre_from_mid[a] = front - mid[a] - (a == 2 ? eye.radius : 0.0f);
    }
  }
  Reset();
  return Status::Ok();
}

void EyeEstimator::Reset() {
  seen_s_ = 0.0f;
  for (Eye& eye : eyes_) {
    eye.aperture = eye.model_aperture;
    eye.open_ref = eye.model_aperture;
    eye.closed_ref = config_.closed_fraction * eye.model_aperture;
  }
}

void EyeEstimator::Update(const Landmarks& lm, float dt, FaceState* state) {
  state->eye_left = EyeState();
  state->eye_right = EyeState();
  if (!lm.success || lm.count < kIbugPoints || !(state->pose.scale > 0.0f)) return;
  const float* qw = state->pose.quat_wxyz;
  const float w = qw[0], x = qw[1], y = qw[2], z = qw[3];
  // Rotation model -> camera (row-major) from the unit quaternion.
  const float R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                      2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                      2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  // Image offsets back into the face's plane: the inverse of s * R's upper-left 2 x 2
  // (exact for points in the model's xy plane, which the eye's outline nearly is).
  const float s = state->pose.scale;
  const float a = s * R[0], b = s * R[1], c = s * R[3], d = s * R[4];
  const float det = a * d - b * c;
  // Beyond ~75 degrees of yaw or pitch the eye's outline is too foreshortened to measure.
  if (!(std::fabs(det) > 0.07f * s * s)) return;
  const float A_inv[4] = {d / det, -b / det, -c / det, a / det};
  if (!(dt >= 0.0f) || !std::isfinite(dt)) dt = 0.0f;
  UpdateEye(eyes_[0], 0, lm, A_inv, dt, R, s, &state->eye_left);
  UpdateEye(eyes_[1], 1, lm, A_inv, dt, R, s, &state->eye_right);
  seen_s_ += dt;
}

void EyeEstimator::UpdateEye(Eye& eye, int side, const Landmarks& lm, const float A_inv[4],
                             float dt, const float R[9], float scale, EyeState* out) {
  if (!eye.usable) return;
  const int ibug[6] = {eye.inner,    eye.outer,    eye.upper[0],
                       eye.upper[1], eye.lower[0], eye.lower[1]};
  for (int i : ibug) {
    if (!(lm.confidence[i] > 0.0f) || !std::isfinite(lm.x_px[i]) || !std::isfinite(lm.y_px[i]))
      return;
  }
  const float mx = 0.5f * (lm.x_px[eye.inner] + lm.x_px[eye.outer]);
  const float my = 0.5f * (lm.y_px[eye.inner] + lm.y_px[eye.outer]);
  float q[6][2];
  for (int i = 0; i < 6; ++i) {
    const float du = lm.x_px[ibug[i]] - mx, dv = lm.y_px[ibug[i]] - my;
    q[i][0] = A_inv[0] * du + A_inv[1] * dv;
    q[i][1] = A_inv[2] * du + A_inv[3] * dv;
  }
  const float ap = Aperture(q);
  eye.aperture = ap;
  // Auto-ranging (EyeConfig): the open level tracks a high percentile of the aperture,
  // the closed level a low one, both within sane fractions of each other.
  const float fall =
      seen_s_ < config_.warm_up_s ? config_.open_fall_warm_up_s : config_.open_fall_s;
  eye.open_ref += Blend(dt, ap > eye.open_ref ? config_.open_rise_s : fall) * (ap - eye.open_ref);
  const float closed_cap = 0.5f * eye.open_ref;
  if (ap < eye.closed_ref) {
    eye.closed_ref = ap;
  } else {
    eye.closed_ref += Blend(dt, config_.closed_rise_s) * (closed_cap - eye.closed_ref);
  }
  eye.closed_ref = std::min(eye.closed_ref, closed_cap);
  const float span = eye.open_ref - eye.closed_ref;
  out->openness = span > 0.0f ? std::max(0.0f, std::min(1.0f, (ap - eye.closed_ref) / span)) : 1.0f;

  if (!lm.pupil_found[side]) return;
  const float px = lm.pupil_x_px[side], py = lm.pupil_y_px[side];
  if (!std::isfinite(px) || !std::isfinite(py)) return;
  out->pupil_found = true;
  out->pupil_x_px = px;
  out->pupil_y_px = py;
  if (out->openness < config_.gaze_min_openness) return;
  // Eyeball centre in the image: the observed corners' midpoint plus the model's offset
  // from it turned by the head. The pupil sits one radius from the centre along the gaze
  // g (model axes); weak perspective sees g's camera x, y scaled by s r, and its camera z
  // points back to the camera (an eye the camera sees looks towards it).
  const float* o = eye.centre_from_mid;
  const float cx = mx + scale * (R[0] * o[0] + R[1] * o[1] + R[2] * o[2]);
  const float cy = my + scale * (R[3] * o[0] + R[4] * o[1] + R[5] * o[2]);
  float gx = (px - cx) / (scale * eye.radius), gy = (py - cy) / (scale * eye.radius);
  const float n2 = gx * gx + gy * gy;
  if (n2 > 0.998f) {
    const float k = std::sqrt(0.998f / n2);
    gx *= k;
    gy *= k;
  }
  const float gz = -std::sqrt(std::max(0.0f, 1.0f - gx * gx - gy * gy));
  // g in model axes = R^T g_cam.
  const float mxg = R[0] * gx + R[3] * gy + R[6] * gz;
  const float myg = R[1] * gx + R[4] * gy + R[7] * gz;
  const float mzg = R[2] * gx + R[5] * gy + R[8] * gz;
  out->gaze_valid = true;
  out->gaze_yaw_deg = std::atan2(mxg, mzg) * kRadToDegF;
  out->gaze_pitch_deg = std::asin(std::max(-1.0f, std::min(1.0f, myg))) * kRadToDegF;
}

}  // namespace myoface
