// OpenSeeFace encoder: our FaceState in the shape of OpenSeeFace's per-face packet.
#include "myoface/platform/sinks/openseeface_encoder.h"

#include <cmath>

#include "finite_value.h"

namespace myoface::sinks {
namespace {

/// Rotates v by the unit quaternion (w, x, y, z): v' = q v q*.
void Rotate(const float q[4], const float v[3], float out[3]) {
  const float w = q[0], x = q[1], y = q[2], z = q[3];
  // t = 2 * cross(q.xyz, v); v' = v + w t + cross(q.xyz, t)
  const float tx = 2 * (y * v[2] - z * v[1]);
  const float ty = 2 * (z * v[0] - x * v[2]);
  const float tz = 2 * (x * v[1] - y * v[0]);
  out[0] = v[0] + w * tx + (y * tz - z * ty);
  out[1] = v[1] + w * ty + (z * tx - x * tz);
  out[2] = v[2] + w * tz + (x * ty - y * tx);
}

}  // namespace

void OpenSeeFaceFaceFrom(const StreamFrame& frame, OpenSeeFaceFace* f, int* nonfinite) {
  int local = 0;
  int* bad = nonfinite != nullptr ? nonfinite : &local;
  const FaceState& s = *frame.state;
  const Landmarks* lm = frame.landmarks;
  *f = OpenSeeFaceFace{};
  f->time = Finite(s.time_s, bad);
  f->id = 0;
  f->width = lm != nullptr ? static_cast<float>(lm->image_width) : 0.0f;
  f->height = lm != nullptr ? static_cast<float>(lm->image_height) : 0.0f;
  f->right_eye_open = 1.0f - Clamp(Finite(s.eye_closure_right, bad), 0.0f, 1.0f);
  f->left_eye_open = 1.0f - Clamp(Finite(s.eye_closure_left, bad), 0.0f, 1.0f);
  f->success = s.valid ? 1 : 0;
  f->pnp_error = Finite(s.residual_px, bad);

  float q[4];
  for (int i = 0; i < 4; ++i) q[i] = Finite(s.pose.quat_wxyz[i], bad);
  const float qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (qn > 1e-6f) {
    for (float& v : q) v /= qn;
  } else {
    q[0] = 1, q[1] = q[2] = q[3] = 0;
  }
  f->quaternion_xyzw[0] = q[1];
  f->quaternion_xyzw[1] = q[2];
  f->quaternion_xyzw[2] = q[3];
  f->quaternion_xyzw[3] = q[0];
  f->euler_deg[0] = Finite(s.pose.pitch_deg, bad);
  f->euler_deg[1] = Finite(s.pose.yaw_deg, bad);
  f->euler_deg[2] = Finite(s.pose.roll_deg, bad);

  // Translation in model units: the model origin's offset from the image centre (pixels
  // divided by the weak-perspective scale), and a depth proxy width/scale (a camera
  // whose focal length equals the image width); all 0 when the scale is unknown.
  const float scale = Finite(s.pose.scale, bad);
  if (scale > 0) {
    const float tx = Finite(s.pose.tx_px, bad), ty = Finite(s.pose.ty_px, bad);
    f->translation[0] = Finite((tx - 0.5f * f->width) / scale, bad);
    f->translation[1] = Finite((ty - 0.5f * f->height) / scale, bad);
    f->translation[2] = Finite(f->width / scale, bad);
  }

  // 2D landmarks (y first on the wire); a missing point is (0, 0) with confidence 0.
  if (lm != nullptr) {
    const int n = lm->count < kOpenSeeFaceLandmarks ? lm->count : kOpenSeeFaceLandmarks;
    for (int k = 0; k < n; ++k) {
      const bool present = std::isfinite(lm->x_px[k]) && std::isfinite(lm->y_px[k]) &&
                           std::isfinite(lm->confidence[k]) && lm->confidence[k] > 0;
      if (!present) continue;
      f->confidence[k] = Clamp(lm->confidence[k], 0.0f, 1.0f);
      f->landmark_x[k] = lm->x_px[k];
      f->landmark_y[k] = lm->y_px[k];
    }
  }

  // 3D points: the deformed rig's 68 points rotated into the camera frame (x right,
  // y down, z forward; relative to the head origin, model units), sent as (x, -y, -z)
  // like OpenSeeFace; 68 and 69 are the centres of the eye contours 36-41 and 42-47.
  if (frame.points3d_model != nullptr) {
    float cam[kOpenSeeFacePoints3d][3] = {};
    for (int k = 0; k < kNum3dLandmarks; ++k) {
      float v[3];
      for (int a = 0; a < 3; ++a) v[a] = Finite(frame.points3d_model[k * 3 + a], bad);
      Rotate(q, v, cam[k]);
    }
    for (int a = 0; a < 3; ++a) {
      float r = 0, l = 0;
      for (int k = 36; k < 42; ++k) r += cam[k][a];
      for (int k = 42; k < 48; ++k) l += cam[k][a];
      cam[68][a] = r / 6.0f;
      cam[69][a] = l / 6.0f;
    }
    for (int k = 0; k < kOpenSeeFacePoints3d; ++k) {
      f->points3d_wire[k][0] = cam[k][0];
      f->points3d_wire[k][1] = -cam[k][1];
      f->points3d_wire[k][2] = -cam[k][2];
    }
  }

  // The 14 features from the solver's action units (bilateral, so left = right):
  //   eye_l/r: 1 - eye closure; eyebrow_updown: max(AU1, AU2) - AU4 (raised +);
  //   eyebrow_steepness: AU4 - AU1 (inner end lowered +); eyebrow_quirk: 0 (no
  //   one-sided brow signal); mouth_corner_updown: AU12 - AU15 (corners up +);
  //   mouth_corner_inout: AU20 - AU18 (stretched out +, puckered in -); mouth_open:
  //   jaw_open; mouth_wide: max(AU20, AU12). Each in -1..1 (0..1 for eyes and mouth).
  const float au1 = AuIntensity(s, 1), au2 = AuIntensity(s, 2), au4 = AuIntensity(s, 4);
  const float au12 = AuIntensity(s, 12), au15 = AuIntensity(s, 15), au18 = AuIntensity(s, 18);
  const float au20 = AuIntensity(s, 20);
  const float updown = Clamp(std::fmax(au1, au2) - au4, -1.0f, 1.0f);
  const float steep = Clamp(au4 - au1, -1.0f, 1.0f);
  const float corner_ud = Clamp(au12 - au15, -1.0f, 1.0f);
  const float corner_io = Clamp(au20 - au18, -1.0f, 1.0f);
  f->features[kOsfEyeL] = f->left_eye_open;
  f->features[kOsfEyeR] = f->right_eye_open;
  f->features[kOsfEyebrowSteepnessL] = steep;
  f->features[kOsfEyebrowUpDownL] = updown;
  f->features[kOsfEyebrowQuirkL] = 0;
  f->features[kOsfEyebrowSteepnessR] = steep;
  f->features[kOsfEyebrowUpDownR] = updown;
  f->features[kOsfEyebrowQuirkR] = 0;
  f->features[kOsfMouthCornerUpDownL] = corner_ud;
  f->features[kOsfMouthCornerInOutL] = corner_io;
  f->features[kOsfMouthCornerUpDownR] = corner_ud;
  f->features[kOsfMouthCornerInOutR] = corner_io;
  f->features[kOsfMouthOpen] = Clamp(Finite(s.jaw_open, bad), 0.0f, 1.0f);
  f->features[kOsfMouthWide] = Clamp(std::fmax(au20, au12), 0.0f, 1.0f);
}

Status OpenSeeFaceEncoder::Init(const StreamNames& names, const EncoderOptions&) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  names_ = names;
  return Status::Ok();
}

Status OpenSeeFaceEncoder::Encode(const StreamFrame& frame, DatagramBatch* out) {
  out->Clear();
  MYOFACE_RETURN_IF_ERROR(ValidateStreamFrame(frame, names_));
  int bad = 0;
  OpenSeeFaceFaceFrom(frame, &face_, &bad);
  static_assert(kOpenSeeFaceFaceBytes <= kDatagramSlotBytes, "slot too small for an OpenSeeFace face");
  WriteOpenSeeFaceFace(face_, out->data[0]);
  out->size[0] = kOpenSeeFaceFaceBytes;
  out->count = 1;
  out->nonfinite_replaced = bad;
  return Status::Ok();
}

}  // namespace myoface::sinks
