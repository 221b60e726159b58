// OpenSeeFace encoder: our frame in the frames, units and layout of facetracker.py.
//
// OpenSeeFace's conventions (tracker.py / facetracker.py):
//   - image points are (row, column) in its arrays and go out column first;
//   - its camera has focal length = image width and principal point (width/2, height/2)
//     applied to (row, column), in that order; camera axes (row, column, depth);
//   - its 3D face model (face_3d) has x to the subject's right, y up, z out of the face,
//     origin at the nose tip (point 30), ~0.63 units between the outer eye corners;
//   - the rotation matrix maps that model into its camera; the packet carries its
//     matrix_to_quaternion and cv2.RQDecomp3x3 angles, the translation of the nose tip,
//     and the 3D points de-rotated into the model frame (normalize_pts3d), as (x, -y, -z).
// Our rig: x to the subject's left, y up, z out of the face; camera x right, y down.
#include "myoface/platform/sinks/openseeface_encoder.h"

#include <cmath>
#include <initializer_list>

#include "finite_value.h"
#include "myoface/core/ibug68.h"
#include "myoface/core/math_constants.h"

namespace myoface::sinks {

const int kOsfToIbug[66] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15, 16,
                            17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33,
                            34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 49, 50, 51,
                            52, 53, 55, 56, 57, 58, 59, 48, 61, 62, 63, 54, 65, 66, 67};

namespace {

// normalize_pts3d's reference sizes, from face_3d: the nose bridge segments 27-28, 28-29,
// 29-30 (y) and the widths 0-16, 36-39, 42-45 (x).
constexpr double kBaseNoseSegments[3] = {0.098503901, 0.090984684, 0.103844017};
constexpr double kBaseWidths[3] = {0.910353938, 0.184675472, 0.184675472};
// Eyeball depth behind the eye-corner midpoint per unit of corner distance (estimate_depth:
// a 12.5 mm eyeball over 30-35 mm between the corners).
constexpr double kEyeballDepthPerCorner = 0.385;

void Mat3Mul(const double a[9], const double b[9], double out[9]) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      out[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
    }
  }
}

void QuatToMat(const float q_wxyz[4], double m[9]) {
  double w = q_wxyz[0], x = q_wxyz[1], y = q_wxyz[2], z = q_wxyz[3];
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 1e-9) || !std::isfinite(n)) {
    w = 0, x = 1, y = 0, z = 0;  // unknown: the frontal pose, 180 deg about x
  } else {
    w /= n, x /= n, y /= n, z /= n;
  }
  m[0] = 1 - 2 * (y * y + z * z), m[1] = 2 * (x * y - w * z), m[2] = 2 * (x * z + w * y);
  m[3] = 2 * (x * y + w * z), m[4] = 1 - 2 * (x * x + z * z), m[5] = 2 * (y * z - w * x);
  m[6] = 2 * (x * z - w * y), m[7] = 2 * (y * z + w * x), m[8] = 1 - 2 * (x * x + y * y);
}

// The rotation taking OpenSeeFace's optical axis (0, 0, 1) onto the ray d (unit): under
// its perspective camera a face that looks along its ray appears frontal.
void RayRotation(const double d[3], double m[9]) {
  const double ax = -d[1], ay = d[0];  // (0, 0, 1) x d
  const double s = std::sqrt(ax * ax + ay * ay), c = d[2];
  m[0] = m[4] = m[8] = 1, m[1] = m[2] = m[3] = m[5] = m[6] = m[7] = 0;
  if (s < 1e-12) return;
  const double ux = ax / s, uy = ay / s, t = 1 - c;
  m[0] = c + ux * ux * t, m[1] = ux * uy * t, m[2] = uy * s;
  m[3] = ux * uy * t, m[4] = c + uy * uy * t, m[5] = -ux * s;
  m[6] = -uy * s, m[7] = ux * s, m[8] = c;
}

double Dist3(const float* a, const float* b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

void OsfMatrixToQuaternion(const double m[9], float out[4]) {
  auto M = [m](int r, int c) { return m[r * 3 + c]; };
  double t, q[4];
  if (M(2, 2) < 0) {
    if (M(0, 0) > M(1, 1)) {
      t = 1 + M(0, 0) - M(1, 1) - M(2, 2);
      q[0] = t, q[1] = M(0, 1) + M(1, 0), q[2] = M(2, 0) + M(0, 2), q[3] = M(1, 2) - M(2, 1);
    } else {
      t = 1 - M(0, 0) + M(1, 1) - M(2, 2);
      q[0] = M(0, 1) + M(1, 0), q[1] = t, q[2] = M(1, 2) + M(2, 1), q[3] = M(2, 0) - M(0, 2);
    }
  } else {
    if (M(0, 0) < -M(1, 1)) {
      t = 1 - M(0, 0) - M(1, 1) + M(2, 2);
      q[0] = M(2, 0) + M(0, 2), q[1] = M(1, 2) + M(2, 1), q[2] = t, q[3] = M(0, 1) - M(1, 0);
    } else {
      t = 1 + M(0, 0) + M(1, 1) + M(2, 2);
      q[0] = M(1, 2) - M(2, 1), q[1] = M(2, 0) - M(0, 2), q[2] = M(0, 1) - M(1, 0), q[3] = t;
    }
  }
  const double k = t > 0 ? 0.5 / std::sqrt(t) : 0.0;
  for (int i = 0; i < 4; ++i) out[i] = static_cast<float>(q[i] * k);
}

void OsfRqDecompEuler(const double m[9], float out[3]) {
  // OpenCV's RQDecomp3x3: Givens rotations Qx, Qy, Qz zero M(2,1), M(2,0), M(1,0) in turn;
  // then the ambiguity is resolved so that R's first two diagonal entries are positive.
  constexpr double kEps = 2.220446049250313e-16;
  double M[9], R[9];
  for (int i = 0; i < 9; ++i) M[i] = m[i];
  double s = std::fabs(M[7]) > kEps ? M[7] : 0.0, c = std::fabs(M[7]) > kEps ? M[8] : 1.0;
  double z = 1.0 / std::sqrt(c * c + s * s);
  c *= z, s *= z;
  double Qx[9] = {1, 0, 0, 0, c, s, 0, -s, c};
  Mat3Mul(M, Qx, R);
  R[7] = 0;
  s = std::fabs(R[6]) > kEps ? -R[6] : 0.0, c = std::fabs(R[6]) > kEps ? R[8] : 1.0;
  z = 1.0 / std::sqrt(c * c + s * s);
  c *= z, s *= z;
  double Qy[9] = {c, 0, -s, 0, 1, 0, s, 0, c};
  Mat3Mul(R, Qy, M);
  M[6] = 0;
  s = std::fabs(M[3]) > kEps ? M[3] : 0.0, c = std::fabs(M[3]) > kEps ? M[4] : 1.0;
  z = 1.0 / std::sqrt(c * c + s * s);
  c *= z, s *= z;
  double Qz[9] = {c, s, 0, -s, c, 0, 0, 0, 1};
  Mat3Mul(M, Qz, R);
  R[3] = 0;
  auto transpose = [](double* q) {
    for (int r = 0; r < 3; ++r) {
      for (int k = r + 1; k < 3; ++k) {
        const double t = q[r * 3 + k];
        q[r * 3 + k] = q[k * 3 + r];
        q[k * 3 + r] = t;
      }
    }
  };
  if (R[0] < 0) {
    if (R[4] < 0) {
      Qz[0] *= -1, Qz[1] *= -1, Qz[3] *= -1, Qz[4] *= -1;
    } else {
      transpose(Qz);
      Qy[0] *= -1, Qy[2] *= -1, Qy[6] *= -1, Qy[8] *= -1;
    }
  } else if (R[4] < 0) {
    transpose(Qz);
    transpose(Qy);
    Qx[4] *= -1, Qx[5] *= -1, Qx[7] *= -1, Qx[8] *= -1;
  }
  auto acos_clamped = [](double v) { return std::acos(v < -1 ? -1 : (v > 1 ? 1 : v)); };
  out[0] = static_cast<float>(acos_clamped(Qx[4]) * (Qx[5] >= 0 ? 1 : -1) * 180.0 / kPi);
  out[1] = static_cast<float>(acos_clamped(Qy[0]) * (Qy[6] >= 0 ? 1 : -1) * 180.0 / kPi);
  out[2] = static_cast<float>(acos_clamped(Qz[0]) * (Qz[1] >= 0 ? 1 : -1) * 180.0 / kPi);
}

void OpenSeeFaceFaceFrom(const StreamFrame& frame, const ReceiverValues& values, double time,
                         OpenSeeFaceFace* f, int* nonfinite) {
  int local = 0;
  int* bad = nonfinite != nullptr ? nonfinite : &local;
  const FaceState& s = *frame.state;
  const Landmarks* lm = frame.landmarks;
  *f = OpenSeeFaceFace{};
  f->time = Finite(time, bad);
  f->id = 0;
  const double w = lm != nullptr && lm->image_width > 0 ? lm->image_width : 0.0;
  const double h = lm != nullptr && lm->image_height > 0 ? lm->image_height : 0.0;
  f->width = static_cast<float>(w);
  f->height = static_cast<float>(h);
  // OpenSeeFace's eye_blink: 1 open .. 0 closed, right eye first.
  f->right_eye_open = values.eye_open_right;
  f->left_eye_open = values.eye_open_left;
  f->success = s.valid || s.holding ? 1 : 0;
  f->pnp_error = Finite(s.residual_px, bad);

  // ---- 3D points in OpenSeeFace's model frame -----------------------------------------
  // Ours relative to the nose tip, x mirrored (its x is the subject's right), scaled as
  // normalize_pts3d scales: y by the nose bridge, x by the face and eye widths, z with the
  // mean of the two. The scale also converts model units to OpenSeeFace units.
  const float* P = frame.points3d_model;
  double sx = 0, sy = 0;
  if (P != nullptr) {
    auto at = [P](int k, int a) { return static_cast<double>(P[k * 3 + a]); };
    double ry = 0, rx = 0;
    const int bridge = kIbugNoseBridge.first;  // 27-28, 28-29, 29-30
    for (int i = 0; i < 3; ++i)
      ry += (at(bridge + i, 1) - at(bridge + i + 1, 1)) / kBaseNoseSegments[i];
    // Jaw ends 0-16, right eye corners 36-39, left eye corners 42-45.
    const int wa[3] = {kIbugJaw.first, kIbugEyeRight.first, kIbugEyeLeft.first};
    const int wb[3] = {kIbugJaw.last(), kIbugEyeRight.first + 3, kIbugEyeLeft.first + 3};
    for (int i = 0; i < 3; ++i) rx += std::fabs(at(wa[i], 0) - at(wb[i], 0)) / kBaseWidths[i];
    sy = ry > 1e-9 && std::isfinite(ry) ? 3.0 / ry : 0.0;
    sx = rx > 1e-9 && std::isfinite(rx) ? 3.0 / rx : 0.0;
  }
  const double sz = 0.5 * (sx + sy);
  if (P != nullptr && sx > 0 && sy > 0) {
    float pts[kOpenSeeFacePoints3d][3] = {};
    for (int k = 0; k < 66; ++k) {
      const int i = kOsfToIbug[k];
      pts[k][0] = static_cast<float>(-(P[i * 3] - P[30 * 3]) * sx);
      pts[k][1] = static_cast<float>((P[i * 3 + 1] - P[30 * 3 + 1]) * sy);
      pts[k][2] = static_cast<float>((P[i * 3 + 2] - P[30 * 3 + 2]) * sz);
    }
    // Eyeball centres as estimate_depth places them: 0.385 corner distances behind the
    // corners' midpoint. Pupils: at rest in the middle of the eye opening (the mean of the
    // four lid points, where its gaze model finds the iris of an eye looking ahead),
    // moved by the gaze on a sphere of that radius.
    const EyeState* eyes[2] = {&s.eye_right, &s.eye_left};
    const int first[2] = {kIbugEyeRight.first, kIbugEyeLeft.first};
    for (int e = 0; e < 2; ++e) {
      const float* a = pts[first[e]];
      const float* b = pts[first[e] + 3];
      const double r = kEyeballDepthPerCorner * Dist3(a, b);
      double open_mid[2] = {0, 0};
      for (int k : {1, 2, 4, 5}) {  // the four lid points, corners excluded
        open_mid[0] += pts[first[e] + k][0] / 4.0;
        open_mid[1] += pts[first[e] + k][1] / 4.0;
      }
      const double centre_z = 0.5 * (a[2] + b[2]) - r;
      double dir[3] = {0, 0, 1};
      const EyeState& es = *eyes[e];
      if (es.gaze_valid && std::isfinite(es.gaze_yaw_deg) && std::isfinite(es.gaze_pitch_deg)) {
        const double yaw = es.gaze_yaw_deg * kPi / 180.0, pitch = es.gaze_pitch_deg * kPi / 180.0;
        // + yaw turns the eye to the subject's left, which is -x here.
        dir[0] = -std::sin(yaw) * std::cos(pitch);
        dir[1] = std::sin(pitch);
        dir[2] = std::cos(yaw) * std::cos(pitch);
      }
      pts[68 + e][0] = static_cast<float>(0.5 * (a[0] + b[0]));
      pts[68 + e][1] = static_cast<float>(0.5 * (a[1] + b[1]));
      pts[68 + e][2] = static_cast<float>(centre_z);
      pts[66 + e][0] = static_cast<float>(open_mid[0] + r * dir[0]);
      pts[66 + e][1] = static_cast<float>(open_mid[1] + r * dir[1]);
      pts[66 + e][2] = static_cast<float>(centre_z + r * dir[2]);
    }
    for (int k = 0; k < kOpenSeeFacePoints3d; ++k) {
      f->points3d_wire[k][0] = Finite(pts[k][0], bad);
      f->points3d_wire[k][1] = Finite(-pts[k][1], bad);
      f->points3d_wire[k][2] = Finite(-pts[k][2], bad);
    }
  }

  // ---- 2D points: OpenSeeFace's 66 + the two pupils, column then row ------------------
  if (lm != nullptr) {
    auto put = [&](int k, int i) {
      if (i < 0 || i >= lm->count) return;
      const bool present = std::isfinite(lm->x_px[i]) && std::isfinite(lm->y_px[i]) &&
                           std::isfinite(lm->confidence[i]) && lm->confidence[i] > 0;
      if (!present) return;
      f->confidence[k] = Clamp(lm->confidence[i], 0.0f, 1.0f);
      f->landmark_x[k] = lm->x_px[i];
      f->landmark_y[k] = lm->y_px[i];
    };
    for (int k = 0; k < 66; ++k) put(k, kOsfToIbug[k]);
    // Pupils where the eyes stage found them; otherwise OpenSeeFace's own fallback when
    // its gaze model has no answer (get_eye_state): point (0, 0) with confidence 0.
    const EyeState* eyes[2] = {&s.eye_right, &s.eye_left};
    for (int e = 0; e < 2; ++e) {
      const EyeState& es = *eyes[e];
      if (es.pupil_found && std::isfinite(es.pupil_x_px) && std::isfinite(es.pupil_y_px)) {
        f->landmark_x[66 + e] = es.pupil_x_px;
        f->landmark_y[66 + e] = es.pupil_y_px;
        f->confidence[66 + e] = 1.0f;
      }
    }
  }

  // ---- Pose -----------------------------------------------------------------------------
  // rmat = Rray * S * R * D: D mirrors its model's x onto ours, R is our model -> camera,
  // S swaps our camera (x right, y down) into its (row, column) order, and Rray turns its
  // optical axis onto its ray to the nose tip (its principal point differs from ours).
  double R[9];
  QuatToMat(s.pose.quat_wxyz, R);
  double SR[9], SRD[9];
  for (int c = 0; c < 3; ++c) SR[c] = R[3 + c], SR[3 + c] = R[c], SR[6 + c] = R[6 + c];
  for (int r = 0; r < 3; ++r)
    SRD[r * 3] = -SR[r * 3], SRD[r * 3 + 1] = SR[r * 3 + 1], SRD[r * 3 + 2] = SR[r * 3 + 2];
  double rmat[9];
  for (int i = 0; i < 9; ++i) rmat[i] = SRD[i];
  const float scale = Finite(s.pose.scale, bad);
  if (w > 0 && scale > 0 && sx > 0) {
    // The nose tip's image position: its landmark, else the projected rig point, else
    // the model origin.
    double col = Finite(s.pose.tx_px, bad), row = Finite(s.pose.ty_px, bad);
    if (lm != nullptr && lm->count > 30 && lm->confidence[30] > 0 && std::isfinite(lm->x_px[30]) &&
        std::isfinite(lm->y_px[30])) {
      col = lm->x_px[30], row = lm->y_px[30];
    } else if (P != nullptr) {
      col += scale * (R[0] * P[90] + R[1] * P[91] + R[2] * P[92]);
      row += scale * (R[3] * P[90] + R[4] * P[91] + R[5] * P[92]);
    }
    // Units: OpenSeeFace units per model unit from the outer eye corners' spacing in x
    // (sx); its depth is focal / scale with focal = image width.
    const double depth = sx * w / scale;
    const double t[3] = {(row - 0.5 * w) * depth / w, (col - 0.5 * h) * depth / w, depth};
    const double n = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    const double d[3] = {t[0] / n, t[1] / n, t[2] / n};
    double ray[9];
    RayRotation(d, ray);
    Mat3Mul(ray, SRD, rmat);
    for (int a = 0; a < 3; ++a) f->translation[a] = Finite(static_cast<float>(t[a]), bad);
  }
  OsfMatrixToQuaternion(rmat, f->quaternion_xyzw);
  OsfRqDecompEuler(rmat, f->euler_deg);
  for (float& v : f->quaternion_xyzw) v = Finite(v, bad);
  for (float& v : f->euler_deg) v = Finite(v, bad);

  for (int k = 0; k < kOpenSeeFaceFeatures; ++k)
    f->features[k] = Finite(values.osf_features[k], bad);
}

Status OpenSeeFaceEncoder::Init(const StreamNames& names, const EncoderOptions&) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  MYOFACE_RETURN_IF_ERROR(retarget_.Init(names));
  names_ = names;
  sent_any_ = false;
  last_time_ = 0, last_gap_ = 1.0 / 30.0, time_offset_ = 0;
  return Status::Ok();
}

Status OpenSeeFaceEncoder::Encode(const StreamFrame& frame, DatagramBatch* out) {
  out->Clear();
  MYOFACE_RETURN_IF_ERROR(ValidateStreamFrame(frame, names_));
  const FaceState& s = *frame.state;
  // facetracker.py sends a packet only for a face it tracks: none while no face is known.
  if (!s.valid && !s.holding) return Status::Ok();
  int bad = 0;
  // Its time is the capture's wall clock (time.time()); ours when known, else the
  // source clock, made strictly increasing across source restarts.
  double t = frame.unix_time_s > 0 ? frame.unix_time_s : Finite(s.time_s, &bad);
  t += time_offset_;
  if (sent_any_ && !(t > last_time_)) {
    time_offset_ += last_time_ + last_gap_ - t;
    t = last_time_ + last_gap_;
  } else if (sent_any_) {
    last_gap_ = t - last_time_;
  }
  sent_any_ = true;
  last_time_ = t;
  const ReceiverValues& v = ReceiverValuesOf(frame, retarget_, &values_);
  OpenSeeFaceFaceFrom(frame, v, t, &face_, &bad);
  static_assert(kOpenSeeFaceFaceBytes <= kDatagramSlotBytes,
                "slot too small for an OpenSeeFace face");
  WriteOpenSeeFaceFace(face_, out->data[0]);
  out->size[0] = kOpenSeeFaceFaceBytes;
  out->count = 1;
  out->nonfinite_replaced = bad;
  return Status::Ok();
}

}  // namespace myoface::sinks
