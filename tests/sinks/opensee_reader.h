#pragma once
// A test decoder of OpenSeeFace packets written from OpenSeeFace's own receiver code
// (github.com/emilianavt/OpenSeeFace): Unity/OpenSee.cs OpenSeeData.readFromPacket, the
// head pose OpenSeeIKTarget.cs derives from it, and the blink and gaze parts of
// Examples/OpenSeeVRMDriver.cs. Never from our encoder. Test-only.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "unity_math.h"

namespace myoface::sinks::test {

/// OpenSee.cs OpenSeeData, the fields readFromPacket fills.
struct OpenSeeData {
  static constexpr int kPoints = 68;
  static constexpr std::size_t kPacketFrameSize = 8 + 4 + 2 * 4 + 2 * 4 + 1 + 4 + 3 * 4 + 3 * 4 +
                                                  4 * 4 + 4 * 68 + 4 * 2 * 68 + 4 * 3 * 70 + 4 * 14;
  double time = 0;
  int id = 0;
  unity::Vector2 cameraResolution;
  float rightEyeOpen = 0, leftEyeOpen = 0;
  bool got3DPoints = false;
  float fit3DError = 0;
  unity::Quaternion rawQuaternion;
  unity::Vector3 rawEuler;
  unity::Vector3 rotation;  ///< rawEuler with OpenSee.cs's z - 90 and -(x + 180).
  unity::Vector3 translation;
  float confidence[kPoints] = {};
  unity::Vector2 points[kPoints];
  unity::Vector3 points3D[kPoints + 2];
  // OpenSeeFeatures
  float EyeLeft = 0, EyeRight = 0, EyebrowSteepnessLeft = 0, EyebrowUpDownLeft = 0,
        EyebrowQuirkLeft = 0, EyebrowSteepnessRight = 0, EyebrowUpDownRight = 0,
        EyebrowQuirkRight = 0, MouthCornerUpDownLeft = 0, MouthCornerInOutLeft = 0,
        MouthCornerUpDownRight = 0, MouthCornerInOutRight = 0, MouthOpen = 0, MouthWide = 0;
};

namespace opensee_detail {
// C#'s BitConverter on a little-endian machine.
inline float ReadFloat(const uint8_t* b, std::size_t* o) {
  uint32_t v = uint32_t{b[*o]} | uint32_t{b[*o + 1]} << 8 | uint32_t{b[*o + 2]} << 16 |
               uint32_t{b[*o + 3]} << 24;
  float f;
  std::memcpy(&f, &v, 4);
  *o += 4;
  return f;
}
// C#'s % keeps the dividend's sign, like std::fmod.
inline float CsMod(float a, float b) { return std::fmod(a, b); }
}  // namespace opensee_detail

/// OpenSee.performReception: a datagram is taken only if its size is a whole number of
/// packet frames; then readFromPacket per frame. Returns the number of faces read.
inline int ReadOpenSeePackets(const uint8_t* b, std::size_t received, OpenSeeData* out,
                              int max_faces) {
  using opensee_detail::ReadFloat;
  if (received < 1 || received % OpenSeeData::kPacketFrameSize != 0) return 0;
  int n = 0;
  for (std::size_t offset = 0; offset < received && n < max_faces;
       offset += OpenSeeData::kPacketFrameSize) {
    OpenSeeData& d = out[n++];
    std::size_t o = offset;
    uint64_t tv = 0;
    for (int i = 0; i < 8; ++i) tv |= uint64_t{b[o + i]} << (8 * i);
    std::memcpy(&d.time, &tv, 8);
    o += 8;
    uint32_t iv = uint32_t{b[o]} | uint32_t{b[o + 1]} << 8 | uint32_t{b[o + 2]} << 16 |
                  uint32_t{b[o + 3]} << 24;
    std::memcpy(&d.id, &iv, 4);
    o += 4;
    // readVector2: (x, y) as sent. readVector3: (x, -y, z).
    d.cameraResolution.x = ReadFloat(b, &o);
    d.cameraResolution.y = ReadFloat(b, &o);
    d.rightEyeOpen = ReadFloat(b, &o);
    d.leftEyeOpen = ReadFloat(b, &o);
    d.got3DPoints = b[o] != 0;
    o++;
    d.fit3DError = ReadFloat(b, &o);
    d.rawQuaternion.x = ReadFloat(b, &o);
    d.rawQuaternion.y = ReadFloat(b, &o);
    d.rawQuaternion.z = ReadFloat(b, &o);
    d.rawQuaternion.w = ReadFloat(b, &o);
    d.rawEuler.x = ReadFloat(b, &o);
    d.rawEuler.y = -ReadFloat(b, &o);
    d.rawEuler.z = ReadFloat(b, &o);
    d.rotation = d.rawEuler;
    d.rotation.z = opensee_detail::CsMod(d.rotation.z - 90, 360);
    d.rotation.x = -opensee_detail::CsMod(d.rotation.x + 180, 360);
    const float x = ReadFloat(b, &o), y = ReadFloat(b, &o), z = ReadFloat(b, &o);
    d.translation = {-y, x, -z};
    for (float& c : d.confidence) c = ReadFloat(b, &o);
    for (auto& p : d.points) {
      p.x = ReadFloat(b, &o);
      p.y = ReadFloat(b, &o);
    }
    for (auto& p : d.points3D) {
      p.x = ReadFloat(b, &o);
      p.y = -ReadFloat(b, &o);
      p.z = ReadFloat(b, &o);
    }
    float* f[14] = {&d.EyeLeft,
                    &d.EyeRight,
                    &d.EyebrowSteepnessLeft,
                    &d.EyebrowUpDownLeft,
                    &d.EyebrowQuirkLeft,
                    &d.EyebrowSteepnessRight,
                    &d.EyebrowUpDownRight,
                    &d.EyebrowQuirkRight,
                    &d.MouthCornerUpDownLeft,
                    &d.MouthCornerInOutLeft,
                    &d.MouthCornerUpDownRight,
                    &d.MouthCornerInOutRight,
                    &d.MouthOpen,
                    &d.MouthWide};
    for (float* v : f) *v = ReadFloat(b, &o);
  }
  return n;
}

/// OpenSeeIKTarget.RunUpdate's head rotation, without its smoothing and interpolation:
/// convertedQuaternion from rawQuaternion, calibrated on the first accepted frame
/// (calibrate = true by default: dR = Inverse(converted)), shown as converted * dR.
/// Frames whose time is not later than the last one's are not taken.
class OpenSeeIkTarget {
 public:
  /// False when the frame is skipped (fit error above OpenSee.maxFit3DError = 100, or
  /// not a later time).
  bool Update(const OpenSeeData& d) {
    if (d.fit3DError > 100.0f) return false;
    if (!(d.time > updated_)) return false;
    updated_ = d.time;
    const unity::Quaternion converted{-d.rawQuaternion.y, -d.rawQuaternion.x, d.rawQuaternion.z,
                                      d.rawQuaternion.w};
    unity::Vector3 t = d.translation;
    t.x = -t.x;
    t.z = -t.z;
    if (calibrate_) {
      dR_ = unity::Inverse(converted);
      dT_ = t;
      calibrate_ = false;
    }
    rotation_ = unity::Mul(converted, dR_);
    position_ = {t.x - dT_.x, t.y - dT_.y, t.z - dT_.z};
    return true;
  }
  const unity::Quaternion& localRotation() const { return rotation_; }
  const unity::Vector3& localPosition() const { return position_; }

 private:
  bool calibrate_ = true;
  double updated_ = 0;
  unity::Quaternion dR_{0, 0, -0.70710678f, 0.70710678f};  // Quaternion.Euler(0, 0, -90)
  unity::Vector3 dT_;
  unity::Quaternion rotation_;
  unity::Vector3 position_;
};

/// OpenSeeVRMDriver.BlinkEyes' thresholds (eyeOpenedThreshold 0.55, eyeClosedThreshold
/// 0.2), for a face turned less than its turn boundaries: 0 open .. 1 closed.
inline float VrmDriverBlink(float eye_open) {
  const float open_threshold = 0.55f, closed_threshold = 0.2f;
  if (eye_open > open_threshold) return 0.0f;
  if (eye_open < closed_threshold) return 1.0f;
  return 1.0f - (eye_open - closed_threshold) / (open_threshold - closed_threshold);
}

/// OpenSeeVRMDriver.GetLookParameters for both eyes (gazeCenter 0), averaged as UpdateGaze
/// averages them, then negated as it does for mirrorMotion = false: lookLeftRight > 0 is
/// BlendShapePreset.LookLeft, lookUpDown > 0 LookUp.
inline void VrmDriverLook(const OpenSeeData& d, float* look_left_right, float* look_up_down) {
  auto params = [&d](int gaze_point, int top_right, int top_left, int bottom_right, int bottom_left,
                     float* lr, float* ud) {
    const float border_right = (d.points3D[top_right].x + d.points3D[bottom_right].x) / 2.0f;
    const float border_left = (d.points3D[top_left].x + d.points3D[bottom_left].x) / 2.0f;
    const float horizontal_center = (border_right + border_left) / 2.0f;
    const float horizontal_radius =
        (std::fabs(horizontal_center - border_right) + std::fabs(border_left - horizontal_center)) /
        2.0f;
    const float border_top = (d.points3D[top_right].y + d.points3D[top_left].y) / 2.0f;
    const float border_bottom = (d.points3D[bottom_right].y + d.points3D[bottom_left].y) / 2.0f;
    const float vertical_center = (border_top + border_bottom) / 2.0f;
    const float vertical_radius =
        (std::fabs(vertical_center - border_top) + std::fabs(border_bottom - vertical_center)) /
        2.0f;
    auto clamp1 = [](float v) { return v < -1 ? -1.0f : (v > 1 ? 1.0f : v); };
    *lr = clamp1((d.points3D[gaze_point].x - horizontal_center) / horizontal_radius);
    *ud = clamp1((d.points3D[gaze_point].y - vertical_center) / vertical_radius);
  };
  float lr0, ud0, lr1, ud1;
  params(66, 37, 38, 41, 40, &lr0, &ud0);
  params(67, 43, 44, 47, 46, &lr1, &ud1);
  *look_left_right = -((lr0 + lr1) / 2.0f);
  *look_up_down = (ud0 + ud1) / 2.0f;
}

}  // namespace myoface::sinks::test
