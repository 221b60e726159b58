// Retargeting: one place for what every receiver gets (docs/protocol.md, "Retargeting").
// Init resolves names to indices once; Compute is arithmetic on fixed arrays.
#include "myoface/platform/sinks/retarget.h"

#include <cmath>
#include <cstring>
#include <initializer_list>

#include "finite_value.h"
#include "myoface/core/math_constants.h"

namespace myoface::sinks {

const char* const kArkitShapeNames[kNumArkitShapes] = {
    "eyeBlinkLeft",      "eyeLookDownLeft",    "eyeLookInLeft",
    "eyeLookOutLeft",    "eyeLookUpLeft",      "eyeSquintLeft",
    "eyeWideLeft",       "eyeBlinkRight",      "eyeLookDownRight",
    "eyeLookInRight",    "eyeLookOutRight",    "eyeLookUpRight",
    "eyeSquintRight",    "eyeWideRight",       "jawForward",
    "jawLeft",           "jawRight",           "jawOpen",
    "mouthClose",        "mouthFunnel",        "mouthPucker",
    "mouthLeft",         "mouthRight",         "mouthSmileLeft",
    "mouthSmileRight",   "mouthFrownLeft",     "mouthFrownRight",
    "mouthDimpleLeft",   "mouthDimpleRight",   "mouthStretchLeft",
    "mouthStretchRight", "mouthRollLower",     "mouthRollUpper",
    "mouthShrugLower",   "mouthShrugUpper",    "mouthPressLeft",
    "mouthPressRight",   "mouthLowerDownLeft", "mouthLowerDownRight",
    "mouthUpperUpLeft",  "mouthUpperUpRight",  "browDownLeft",
    "browDownRight",     "browInnerUp",        "browOuterUpLeft",
    "browOuterUpRight",  "cheekPuff",          "cheekSquintLeft",
    "cheekSquintRight",  "noseSneerLeft",      "noseSneerRight",
    "tongueOut"};

const char* const kVrm0ShapeNames[kNumVrm0Shapes] = {
    "Joy", "Angry", "Sorrow",  "Fun",     "A",      "I",        "U",        "E",
    "O",   "Blink", "Blink_L", "Blink_R", "LookUp", "LookDown", "LookLeft", "LookRight"};

const char* const kVrm1ShapeNames[kNumVrm1Shapes] = {
    "happy",  "angry",    "sad",      "relaxed",   "aa",        "ih",
    "ou",     "ee",       "oh",       "blink",     "blinkLeft", "blinkRight",
    "lookUp", "lookDown", "lookLeft", "lookRight", "surprised"};

bool ArkitMapped(int s) {
  switch (s) {
    case kJawForward:
    case kJawLeft:
    case kJawRight:
    case kMouthClose:
    case kMouthLeft:
    case kMouthRight:
    case kMouthRollLower:
    case kMouthRollUpper:
    case kMouthShrugUpper:
    case kMouthPressLeft:
    case kMouthPressRight:
    case kCheekPuff:
    case kTongueOut:
      return false;
    default:
      return s >= 0 && s < kNumArkitShapes;
  }
}

const char* VmcNamesName(VmcNames n) {
  switch (n) {
    case VmcNames::kVrm0:
      return "vrm0";
    case VmcNames::kVrm1:
      return "vrm1";
    case VmcNames::kArkit:
      return "arkit";
  }
  return "unknown";
}

bool ParseVmcNames(const char* name, VmcNames* out) {
  if (name == nullptr) return false;
  for (VmcNames n : {VmcNames::kVrm0, VmcNames::kVrm1, VmcNames::kArkit}) {
    if (std::strcmp(name, VmcNamesName(n)) == 0) {
      *out = n;
      return true;
    }
  }
  return false;
}

namespace {

// Gaze angles that make a "look" shape 1: the eyes' comfortable range, horizontally and
// vertically. ARKit and VRM define 1 as "fully", not as an angle; this is our choice.
constexpr float kLookFullYawDeg = 30.0f;
constexpr float kLookFullPitchDeg = 25.0f;

// One facial signal: a muscle of the rig (per side), else the bilateral FACS AU.
struct SignalSource {
  const char* muscle;
  int au;
  bool negative_range;  // the muscle's range below rest (blink's -0.3..0 is AU5)
};

enum Signal : int {
  kSigBrowInnerL,
  kSigBrowInnerR,
  kSigBrowOuterL,
  kSigBrowOuterR,
  kSigBrowDownL,
  kSigBrowDownR,
  kSigCheekSquintL,
  kSigCheekSquintR,
  kSigLidTightL,
  kSigLidTightR,
  kSigSneerL,
  kSigSneerR,
  kSigUpperUpL,
  kSigUpperUpR,
  kSigSmileL,
  kSigSmileR,
  kSigDimpleL,
  kSigDimpleR,
  kSigFrownL,
  kSigFrownR,
  kSigLowerDownL,
  kSigLowerDownR,
  kSigChinRaise,
  kSigStretchL,
  kSigStretchR,
  kSigPucker,
  kSigFunnel,
  kSigEyeWideL,
  kSigEyeWideR,
  kNumSignals
};
static_assert(kNumSignals <= 32, "Retargeter::kMaxSignals");

// The default rig's muscle names (models/default, docs/muscles.md) and their FACS AUs.
constexpr SignalSource kSignals[kNumSignals] = {
    {"frontalis_medial_L", 1, false},
    {"frontalis_medial_R", 1, false},
    {"frontalis_lateral_L", 2, false},
    {"frontalis_lateral_R", 2, false},
    {"corrugator_L", 4, false},
    {"corrugator_R", 4, false},
    {"orbicularis_oculi_orbital_L", 6, false},
    {"orbicularis_oculi_orbital_R", 6, false},
    {"lid_tightener_L", 7, false},
    {"lid_tightener_R", 7, false},
    {"levator_labii_superioris_alaeque_nasi_L", 9, false},
    {"levator_labii_superioris_alaeque_nasi_R", 9, false},
    {"levator_labii_superioris_L", 10, false},
    {"levator_labii_superioris_R", 10, false},
    {"zygomatic_major_L", 12, false},
    {"zygomatic_major_R", 12, false},
    {"buccinator_L", 14, false},
    {"buccinator_R", 14, false},
    {"depressor_anguli_oris_L", 15, false},
    {"depressor_anguli_oris_R", 15, false},
    {"depressor_labii_inferioris_L", 16, false},
    {"depressor_labii_inferioris_R", 16, false},
    {"mentalis", 17, false},
    {"risorius_L", 20, false},
    {"risorius_R", 20, false},
    {"orbicularis_oris", 18, false},
    {nullptr, 22, false},  // no funneler in the Waters rig: only a rig with AU22 drives it
    {"blink_L", 5, true},
    {"blink_R", 5, true},
};

// ARKit shape <- signal (the per-frame Compute fills the eye, jaw and look shapes itself).
struct ArkitFromSignal {
  ArkitShape shape;
  Signal signal;
};
constexpr ArkitFromSignal kArkitFromSignal[] = {
    {kEyeSquintLeft, kSigLidTightL},
    {kEyeSquintRight, kSigLidTightR},
    {kEyeWideLeft, kSigEyeWideL},
    {kEyeWideRight, kSigEyeWideR},
    {kMouthFunnel, kSigFunnel},
    {kMouthPucker, kSigPucker},
    {kMouthSmileLeft, kSigSmileL},
    {kMouthSmileRight, kSigSmileR},
    {kMouthFrownLeft, kSigFrownL},
    {kMouthFrownRight, kSigFrownR},
    {kMouthDimpleLeft, kSigDimpleL},
    {kMouthDimpleRight, kSigDimpleR},
    {kMouthStretchLeft, kSigStretchL},
    {kMouthStretchRight, kSigStretchR},
    {kMouthShrugLower, kSigChinRaise},
    {kMouthLowerDownLeft, kSigLowerDownL},
    {kMouthLowerDownRight, kSigLowerDownR},
    {kMouthUpperUpLeft, kSigUpperUpL},
    {kMouthUpperUpRight, kSigUpperUpR},
    {kBrowDownLeft, kSigBrowDownL},
    {kBrowDownRight, kSigBrowDownR},
    {kBrowOuterUpLeft, kSigBrowOuterL},
    {kBrowOuterUpRight, kSigBrowOuterR},
    {kCheekSquintLeft, kSigCheekSquintL},
    {kCheekSquintRight, kSigCheekSquintR},
    {kNoseSneerLeft, kSigSneerL},
    {kNoseSneerRight, kSigSneerR},
};

int FindName(int count, const char* const* list, const char* name) {
  if (name == nullptr || list == nullptr) return -1;
  for (int i = 0; i < count; ++i) {
    if (list[i] != nullptr && std::strcmp(list[i], name) == 0) return i;
  }
  return -1;
}

int FindExpression(const StreamNames& names, std::initializer_list<const char*> candidates) {
  for (const char* c : candidates) {
    const int i = FindName(names.num_expressions, names.expression_names, c);
    if (i >= 0) return i;
  }
  return -1;
}

bool AuListed(const StreamNames& names, int au) {
  for (int i = 0; i < names.num_action_units; ++i) {
    if (names.au_numbers != nullptr && names.au_numbers[i] == au) return true;
  }
  return false;
}

float Unit(float v) { return Clamp(v, 0.0f, 1.0f); }
float Signed(float v) { return Clamp(v, -1.0f, 1.0f); }

float Weight(const FaceState& s, int index) {
  if (index < 0 || index >= s.num_expressions) return 0.0f;
  return Unit(s.expression_weight[index]);
}

/// Hamilton product a*b, quaternions as (w, x, y, z).
void QuatMul(const double a[4], const double b[4], double out[4]) {
  out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

// A rotation in the rig's model frame (x the subject's left, y up, z out of the face,
// right-handed) expressed in the avatar's Unity frame (x the avatar's right = the
// subject's right, y up, z the avatar's forward = out of the face): conjugation by the
// reflection diag(-1, 1, 1), which maps the quaternion (w, x, y, z) to (w, x, -y, -z).
void ModelToUnity(const double q_wxyz[4], float out_xyzw[4]) {
  double n = std::sqrt(q_wxyz[0] * q_wxyz[0] + q_wxyz[1] * q_wxyz[1] + q_wxyz[2] * q_wxyz[2] +
                       q_wxyz[3] * q_wxyz[3]);
  if (!(n > 1e-9) || !std::isfinite(n)) {
    out_xyzw[0] = out_xyzw[1] = out_xyzw[2] = 0.0f;
    out_xyzw[3] = 1.0f;
    return;
  }
  if (q_wxyz[0] < 0) n = -n;  // q and -q are one rotation: send the one with w >= 0
  out_xyzw[0] = static_cast<float>(q_wxyz[1] / n);
  out_xyzw[1] = static_cast<float>(-q_wxyz[2] / n);
  out_xyzw[2] = static_cast<float>(-q_wxyz[3] / n);
  out_xyzw[3] = static_cast<float>(q_wxyz[0] / n);
}

// The eye's rotation in the model frame from gaze angles relative to the head: yaw
// about +y (towards the subject's left), then pitch up (about -x).
void EyeRotation(const EyeState& e, float out_xyzw[4]) {
  if (!e.gaze_valid || !std::isfinite(e.gaze_yaw_deg) || !std::isfinite(e.gaze_pitch_deg)) {
    out_xyzw[0] = out_xyzw[1] = out_xyzw[2] = 0.0f;
    out_xyzw[3] = 1.0f;
    return;
  }
  const double y = e.gaze_yaw_deg * kDegToRad, p = -e.gaze_pitch_deg * kDegToRad;
  const double qy[4] = {std::cos(y / 2), 0, std::sin(y / 2), 0};
  const double qx[4] = {std::cos(p / 2), std::sin(p / 2), 0, 0};
  double q[4];
  QuatMul(qy, qx, q);
  ModelToUnity(q, out_xyzw);
}

}  // namespace

Status Retargeter::Init(const StreamNames& names) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  names_ = names;
  for (bool& ok : arkit_source_ok_) ok = false;
  const bool ranges = names.muscle_range_lo != nullptr && names.muscle_range_hi != nullptr;
  for (int g = 0; g < kNumSignals; ++g) {
    const int m = ranges ? FindName(names.num_muscles, names.muscle_names, kSignals[g].muscle) : -1;
    signal_muscle_[g] = static_cast<int16_t>(m);
    signal_ok_[g] = m >= 0 || AuListed(names, kSignals[g].au);
  }
  for (const ArkitFromSignal& a : kArkitFromSignal)
    arkit_source_ok_[a.shape] = signal_ok_[a.signal];
  arkit_source_ok_[kBrowInnerUp] = signal_ok_[kSigBrowInnerL] || signal_ok_[kSigBrowInnerR];
  // Eyes and jaw come from FaceState's own fields (every solver fills them); the looks
  // from the eyes' gaze (0 in frames without one).
  for (ArkitShape s :
       {kEyeBlinkLeft, kEyeBlinkRight, kJawOpen, kEyeLookDownLeft, kEyeLookInLeft, kEyeLookOutLeft,
        kEyeLookUpLeft, kEyeLookDownRight, kEyeLookInRight, kEyeLookOutRight, kEyeLookUpRight}) {
    arkit_source_ok_[s] = true;
  }
  joy_ = FindExpression(names, {"happiness", "joy", "happy"});
  angry_ = FindExpression(names, {"anger", "angry"});
  sorrow_ = FindExpression(names, {"sadness", "sorrow", "sad"});
  fun_ = FindExpression(names, {"fun", "relaxed"});
  surprised_ = FindExpression(names, {"surprise", "surprised"});
  return Status::Ok();
}

float Retargeter::SignalValue(const FaceState& s, int g) const {
  if (!signal_ok_[g]) return 0.0f;
  const int m = signal_muscle_[g];
  if (m < 0 || m >= s.num_muscles) return Unit(AuIntensity(s, kSignals[g].au));
  const float lo = names_.muscle_range_lo[m], hi = names_.muscle_range_hi[m];
  const float rest = Clamp(0.0f, lo, hi);
  const float c = s.contraction[m];
  if (!std::isfinite(c)) return 0.0f;
  if (kSignals[g].negative_range) return rest > lo ? Unit((rest - c) / (rest - lo)) : 0.0f;
  return hi > rest ? Unit((c - rest) / (hi - rest)) : 0.0f;
}

void Retargeter::Compute(const FaceState& s, ReceiverValues* out) const {
  *out = ReceiverValues{};
  float sig[kNumSignals];
  for (int g = 0; g < kNumSignals; ++g) sig[g] = SignalValue(s, g);

  // Eyes: the eyes stage's person-normalised openness, never more open than the lid
  // closure the solver fitted (both are "how open", from different evidence).
  auto open = [](const EyeState& e, float closure) {
    const float o = std::isfinite(e.openness) ? Unit(e.openness) : 1.0f;
    const float c = std::isfinite(closure) ? 1.0f - Unit(closure) : 1.0f;
    return o < c ? o : c;
  };
  out->eye_open_left = open(s.eye_left, s.eye_closure_left);
  out->eye_open_right = open(s.eye_right, s.eye_closure_right);
  const float jaw = std::isfinite(s.jaw_open) ? Unit(s.jaw_open) : 0.0f;

  // ---- ARKit-52 --------------------------------------------------------------------
  float* a = out->arkit;
  for (const ArkitFromSignal& m : kArkitFromSignal) a[m.shape] = sig[m.signal];
  a[kBrowInnerUp] = 0.5f * (sig[kSigBrowInnerL] + sig[kSigBrowInnerR]);
  a[kEyeBlinkLeft] = 1.0f - out->eye_open_left;
  a[kEyeBlinkRight] = 1.0f - out->eye_open_right;
  a[kJawOpen] = jaw;
  // Looks: yaw + turns an eye to the subject's left, i.e. outwards for the left eye and
  // inwards for the right one.
  auto look = [&](const EyeState& e, int down, int in, int out_shape, int up, bool left_eye) {
    if (!e.gaze_valid || !std::isfinite(e.gaze_yaw_deg) || !std::isfinite(e.gaze_pitch_deg)) return;
    const float h = Signed(e.gaze_yaw_deg / kLookFullYawDeg);
    const float v = Signed(e.gaze_pitch_deg / kLookFullPitchDeg);
    const float towards_left = h > 0 ? h : 0.0f, towards_right = h < 0 ? -h : 0.0f;
    a[left_eye ? out_shape : in] = towards_left;
    a[left_eye ? in : out_shape] = towards_right;
    a[up] = v > 0 ? v : 0.0f;
    a[down] = v < 0 ? -v : 0.0f;
  };
  look(s.eye_left, kEyeLookDownLeft, kEyeLookInLeft, kEyeLookOutLeft, kEyeLookUpLeft, true);
  look(s.eye_right, kEyeLookDownRight, kEyeLookInRight, kEyeLookOutRight, kEyeLookUpRight, false);

  // ---- VRM presets ---------------------------------------------------------------------
  // Mouth: open = jaw; wide = lips stretched (AU20) or pulled (AU12); round = puckered
  // (AU18) or funnelled (AU22); wide + round <= 1. Open+neutral = A, wide+closed = I,
  // round+closed = U, wide+open = E, round+open = O; the five sum to at most 1.
  const float wide = Unit(std::fmax(0.5f * (sig[kSigStretchL] + sig[kSigStretchR]),
                                    0.5f * (sig[kSigSmileL] + sig[kSigSmileR])));
  const float round = Unit(std::fmax(sig[kSigPucker], sig[kSigFunnel]));
  const float lips = wide + round;
  const float w = lips > 1.0f ? wide / lips : wide;
  const float r = lips > 1.0f ? round / lips : round;
  const float vis[5] = {jaw * (1.0f - w - r), w * (1.0f - jaw), r * (1.0f - jaw), w * jaw, r * jaw};
  // Blinks: Blink closes both eyes, Blink_L/R add what one eye closes beyond it, so an
  // avatar that sums the three never closes an eye further than it is closed.
  const float close_l = 1.0f - out->eye_open_left, close_r = 1.0f - out->eye_open_right;
  const float both = close_l < close_r ? close_l : close_r;
  // Looks: the mean gaze of the eyes that have one; + yaw = towards the subject's left,
  // which is the avatar's left ("LookLeft": the avatar looks to its left).
  float gy = 0, gp = 0;
  int ng = 0;
  for (const EyeState* e : {&s.eye_left, &s.eye_right}) {
    if (e->gaze_valid && std::isfinite(e->gaze_yaw_deg) && std::isfinite(e->gaze_pitch_deg)) {
      gy += e->gaze_yaw_deg;
      gp += e->gaze_pitch_deg;
      ++ng;
    }
  }
  out->gaze_valid = ng > 0;
  const float h = ng > 0 ? Signed(gy / static_cast<float>(ng) / kLookFullYawDeg) : 0.0f;
  const float v = ng > 0 ? Signed(gp / static_cast<float>(ng) / kLookFullPitchDeg) : 0.0f;
  const float shared[12] = {vis[0],           vis[1],
                            vis[2],           vis[3],
                            vis[4],           both,
                            close_l - both,   close_r - both,
                            v > 0 ? v : 0.0f, v < 0 ? -v : 0.0f,
                            h > 0 ? h : 0.0f, h < 0 ? -h : 0.0f};
  const float emotions[4] = {Weight(s, joy_), Weight(s, angry_), Weight(s, sorrow_),
                             Weight(s, fun_)};
  for (int i = 0; i < 4; ++i) out->vrm0[i] = out->vrm1[i] = emotions[i];
  for (int i = 0; i < 12; ++i) out->vrm0[4 + i] = out->vrm1[4 + i] = shared[i];
  out->vrm1[16] = Weight(s, surprised_);

  // ---- OpenSeeFace features (tracker.py's FeatureExtractor conventions) -------------------
  // Eyes: 0 usual, -1 closed, + wider than usual. Brow steepness: + inner end up relative
  // to the outer one, - outer end up (OpenSeeVRMDriver reads -steepness as browOuterUp).
  // Brow up/down: + raised. Mouth corner up/down: + up (the driver reads it as a smile).
  // In/out: + stretched out, - pulled in (pucker). Open: + open. Wide: + wide, - narrow.
  float* f = out->osf_features;
  f[0] = Signed(out->eye_open_left - 1.0f + sig[kSigEyeWideL]);
  f[1] = Signed(out->eye_open_right - 1.0f + sig[kSigEyeWideR]);
  auto brows = [&](int side, float* steep, float* updown) {
    const float inner = sig[kSigBrowInnerL + side], outer = sig[kSigBrowOuterL + side];
    const float down = sig[kSigBrowDownL + side];
    *steep = Signed(inner - outer - down);
    *updown = Signed(std::fmax(inner, outer) - down);
  };
  brows(0, &f[2], &f[3]);
  f[4] = 0;  // quirk: no one-sided mid-brow signal in the rig
  brows(1, &f[5], &f[6]);
  f[7] = 0;
  f[8] = Signed(sig[kSigSmileL] - sig[kSigFrownL]);
  f[9] = Signed(std::fmax(sig[kSigStretchL], sig[kSigDimpleL]) - sig[kSigPucker]);
  f[10] = Signed(sig[kSigSmileR] - sig[kSigFrownR]);
  f[11] = Signed(std::fmax(sig[kSigStretchR], sig[kSigDimpleR]) - sig[kSigPucker]);
  f[12] = jaw;
  f[13] = Signed(wide - sig[kSigPucker]);

  // ---- Head and eyes in Unity's frame -------------------------------------------------
  // The head relative to frontal: H = F * R (F = diag(1, -1, -1), the solver's frontal
  // pose; docs/solver.md), as a quaternion q_F * q_R with q_F = 180 deg about x.
  double qr[4];
  for (int i = 0; i < 4; ++i)
    qr[i] = std::isfinite(s.pose.quat_wxyz[i]) ? s.pose.quat_wxyz[i] : 0.0;
  if (qr[0] == 0 && qr[1] == 0 && qr[2] == 0 && qr[3] == 0) qr[1] = 1;  // unknown: frontal
  const double qf[4] = {0, 1, 0, 0};
  double qh[4];
  QuatMul(qf, qr, qh);
  ModelToUnity(qh, out->head_unity_xyzw);
  EyeRotation(s.eye_left, out->eye_left_unity_xyzw);
  EyeRotation(s.eye_right, out->eye_right_unity_xyzw);

  // Never NaN on the wire: every input above was checked, this is the last guard.
  int bad = 0;
  for (float& x : out->arkit) x = Finite(x, &bad);
  for (float& x : out->vrm0) x = Finite(x, &bad);
  for (float& x : out->vrm1) x = Finite(x, &bad);
  for (float& x : out->osf_features) x = Finite(x, &bad);
}

const ReceiverValues& ReceiverValuesOf(const StreamFrame& frame, const Retargeter& fallback,
                                       ReceiverValues* scratch) {
  if (frame.receiver != nullptr) return *frame.receiver;
  fallback.Compute(*frame.state, scratch);
  return *scratch;
}

}  // namespace myoface::sinks
