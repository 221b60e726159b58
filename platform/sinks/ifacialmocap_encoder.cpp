// iFacialMocap encoder: ReceiverValues as the phone app's text datagram. Formatting is
// snprintf into the batch's fixed slot (no allocation); the size is checked, never cut.
#include "myoface/platform/sinks/ifacialmocap_encoder.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "finite_value.h"
#include "myoface/core/math_constants.h"

namespace myoface::sinks {
namespace {

// iFacialMocap's names in ArkitShape order: ARKit's, "Left"/"Right" of a side written
// "_L"/"_R"; mouthLeft/Right and jawLeft/Right (motions, not sides) keep their names.
const char* const kNames[kNumArkitShapes] = {
    "eyeBlink_L",     "eyeLookDown_L",  "eyeLookIn_L",      "eyeLookOut_L",     "eyeLookUp_L",
    "eyeSquint_L",    "eyeWide_L",      "eyeBlink_R",       "eyeLookDown_R",    "eyeLookIn_R",
    "eyeLookOut_R",   "eyeLookUp_R",    "eyeSquint_R",      "eyeWide_R",        "jawForward",
    "jawLeft",        "jawRight",       "jawOpen",          "mouthClose",       "mouthFunnel",
    "mouthPucker",    "mouthLeft",      "mouthRight",       "mouthSmile_L",     "mouthSmile_R",
    "mouthFrown_L",   "mouthFrown_R",   "mouthDimple_L",    "mouthDimple_R",    "mouthStretch_L",
    "mouthStretch_R", "mouthRollLower", "mouthRollUpper",   "mouthShrugLower",  "mouthShrugUpper",
    "mouthPress_L",   "mouthPress_R",   "mouthLowerDown_L", "mouthLowerDown_R", "mouthUpperUp_L",
    "mouthUpperUp_R", "browDown_L",     "browDown_R",       "browInnerUp",      "browOuterUp_L",
    "browOuterUp_R",  "cheekPuff",      "cheekSquint_L",    "cheekSquint_R",    "noseSneer_L",
    "noseSneer_R",    "tongueOut"};

}  // namespace

const char* IFacialMocapShapeName(int s) { return s >= 0 && s < kNumArkitShapes ? kNames[s] : ""; }

void UnityEulerDegrees(const float q[4], float out[3]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  // Matrix entries of R = Ry * Rx * Rz: m12 = -sin(ex), m02/m22 give ey, m10/m11 give ez.
  const double m12 = 2 * (y * z - w * x);
  const double m02 = 2 * (x * z + w * y), m22 = 1 - 2 * (x * x + y * y);
  const double m10 = 2 * (x * y + w * z), m11 = 1 - 2 * (x * x + z * z);
  const double s = -m12 < -1 ? -1 : (-m12 > 1 ? 1 : -m12);
  out[0] = static_cast<float>(std::asin(s) * kRadToDeg);
  out[1] = static_cast<float>(std::atan2(m02, m22) * kRadToDeg);
  out[2] = static_cast<float>(std::atan2(m10, m11) * kRadToDeg);
}

Status IFacialMocapEncoder::Init(const StreamNames& names, const EncoderOptions&) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  MYOFACE_RETURN_IF_ERROR(retarget_.Init(names));
  names_ = names;
  return Status::Ok();
}

Status IFacialMocapEncoder::Encode(const StreamFrame& frame, DatagramBatch* out) {
  out->Clear();
  MYOFACE_RETURN_IF_ERROR(ValidateStreamFrame(frame, names_));
  const FaceState& s = *frame.state;
  // The app sends only while it tracks a face.
  if (!s.valid && !s.holding) return Status::Ok();
  const ReceiverValues& v = ReceiverValuesOf(frame, retarget_, &values_);
  int bad = 0;
  char* buf = reinterpret_cast<char*>(out->data[0]);
  const std::size_t cap = kSafeDatagramBytes;
  std::size_t n = 0;
  bool fits = true;
  auto put = [&](int w) {
    if (w < 0 || static_cast<std::size_t>(w) >= cap - n) {
      fits = false;
      return;
    }
    n += static_cast<std::size_t>(w);
  };
  for (int i = 0; i < kNumArkitShapes && fits; ++i) {
    const float x = Clamp(Finite(v.arkit[i], &bad), 0.0f, 1.0f);
    put(std::snprintf(buf + n, cap - n, "%s-%d|", kNames[i],
                      static_cast<int>(std::lround(100.0f * x))));
  }
  const struct {
    const char* name;
    const float* q;
  } rots[3] = {{"head", v.head_unity_xyzw},
               {"rightEye", v.eye_right_unity_xyzw},
               {"leftEye", v.eye_left_unity_xyzw}};
  for (int r = 0; r < 3 && fits; ++r) {
    float e[3];
    UnityEulerDegrees(rots[r].q, e);
    for (float& a : e) a = Finite(a, &bad);
    put(std::snprintf(buf + n, cap - n, "%s%s#%.4f,%.4f,%.4f|", r == 0 ? "=" : "", rots[r].name,
                      static_cast<double>(e[0]), static_cast<double>(e[1]),
                      static_cast<double>(e[2])));
  }
  if (!fits) {
    out->Clear();
    return Status::Error(StatusCode::kInternal,
                         "ifacialmocap encoder: datagram longer than %zu bytes", cap);
  }
  out->size[0] = n;  // the text without a terminating NUL, as the app sends it
  out->count = 1;
  out->nonfinite_replaced = bad;
  return Status::Ok();
}

}  // namespace myoface::sinks
