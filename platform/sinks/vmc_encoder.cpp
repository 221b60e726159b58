// The VMC protocol encoder (performer -> marionette). One bundle per frame, 640
// bytes: /VMC/Ext/OK, /VMC/Ext/T, /VMC/Ext/Bone/Pos, 12 x /VMC/Ext/Blend/Val, Apply.
#include "myoface/platform/sinks/vmc_encoder.h"

#include <cmath>
#include <cstring>
#include <initializer_list>

#include "finite_value.h"
#include "osc_sizes.h"
#include "osc_writer.h"

namespace myoface::sinks {

const char* const kVmcBlendShapeNames[kNumVmcBlendShapes] = {
    "Joy", "Angry", "Sorrow", "Fun", "Surprised", "A", "I", "U", "E", "O", "Blink_L", "Blink_R"};

namespace {

int FindExpression(const StreamNames& names, std::initializer_list<const char*> candidates) {
  for (const char* c : candidates) {
    for (int i = 0; i < names.num_expressions; ++i) {
      if (names.expression_names != nullptr && names.expression_names[i] != nullptr &&
          std::strcmp(names.expression_names[i], c) == 0) {
        return i;
      }
    }
  }
  return -1;
}

float Weight(const FaceState& s, int index) {
  if (index < 0 || index >= s.num_expressions) return 0.0f;
  return Clamp(s.expression_weight[index], 0.0f, 1.0f);
}

/// Hamilton product a*b, quaternions as (w, x, y, z).
void QuatMul(const double a[4], const double b[4], double out[4]) {
  out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

}  // namespace

VmcExpressionMap MapVmcExpressions(const StreamNames& names) {
  VmcExpressionMap m;
  m.joy = FindExpression(names, {"happiness", "joy", "happy"});
  m.angry = FindExpression(names, {"anger", "angry"});
  m.sorrow = FindExpression(names, {"sadness", "sorrow", "sad"});
  m.fun = FindExpression(names, {"fun"});
  m.surprised = FindExpression(names, {"surprise", "surprised"});
  return m;
}

void VmcBlendShapesFrom(const FaceState& s, const VmcExpressionMap& map, float out[kNumVmcBlendShapes]) {
  // Mouth shapes from three 0..1 cues: how far the jaw is open, how wide the lips are
  // stretched (AU20 lip stretcher, AU12 lip corner puller), how round they are (AU18
  // pucker, AU22 funneler). Open+neutral lips = A, wide+closed = I, round+closed = U,
  // wide+open = E, round+open = O; the five sum to at most 1.
  const float open = Clamp(s.jaw_open, 0.0f, 1.0f);
  const float wide = Clamp(std::fmax(AuIntensity(s, 20), AuIntensity(s, 12)), 0.0f, 1.0f);
  const float round = Clamp(std::fmax(AuIntensity(s, 18), AuIntensity(s, 22)), 0.0f, 1.0f);
  // Share the lip shape between wide and round so that wide + round <= 1.
  const float lips = wide + round;
  const float w = lips > 1.0f ? wide / lips : wide;
  const float r = lips > 1.0f ? round / lips : round;
  out[0] = Weight(s, map.joy);
  out[1] = Weight(s, map.angry);
  out[2] = Weight(s, map.sorrow);
  out[3] = Weight(s, map.fun);
  out[4] = Weight(s, map.surprised);
  out[5] = open * (1.0f - w - r);  // A
  out[6] = w * (1.0f - open);      // I
  out[7] = r * (1.0f - open);      // U
  out[8] = w * open;               // E
  out[9] = r * open;               // O
  out[10] = Clamp(s.eye_closure_left, 0.0f, 1.0f);   // Blink_L: subject's left eye
  out[11] = Clamp(s.eye_closure_right, 0.0f, 1.0f);  // Blink_R
}

Status VmcEncoder::Init(const StreamNames& names, const EncoderOptions& options) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  if (!(options.vmc_metres_per_model_unit > 0) || !std::isfinite(options.vmc_metres_per_model_unit)) {
    return Status::Error(StatusCode::kInvalidArgument, "vmc_metres_per_model_unit %g must be > 0",
                         static_cast<double>(options.vmc_metres_per_model_unit));
  }
  names_ = names;
  map_ = MapVmcExpressions(names);
  options_ = options;
  return Status::Ok();
}

Status VmcEncoder::Encode(const StreamFrame& frame, DatagramBatch* out) {
  out->Clear();
  MYOFACE_RETURN_IF_ERROR(ValidateStreamFrame(frame, names_));
  const FaceState& s = *frame.state;
  int bad = 0;

  // Head rotation in Unity's frame (x right, y up, z forward, left-handed), built from
  // the solver's Euler angles as Unity composes them: q = Qy(yaw) * Qx(pitch) * Qz(roll).
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  const double yaw = Finite(s.pose.yaw_deg, &bad) * kDegToRad;
  const double pitch = Finite(s.pose.pitch_deg, &bad) * kDegToRad;
  const double roll = Finite(s.pose.roll_deg, &bad) * kDegToRad;
  const double qy[4] = {std::cos(yaw / 2), 0, std::sin(yaw / 2), 0};
  const double qx[4] = {std::cos(pitch / 2), std::sin(pitch / 2), 0, 0};
  const double qz[4] = {std::cos(roll / 2), 0, 0, std::sin(roll / 2)};
  double tmp[4], q[4];
  QuatMul(qy, qx, tmp);
  QuatMul(tmp, qz, q);

  // Head position: the model origin's offset from the image centre, in model units
  // (pixels / scale), y flipped to up, converted to metres; depth is unknown (weak
  // perspective) and sent as 0.
  float pos[3] = {0, 0, 0};
  const float scale = Finite(s.pose.scale, &bad);
  if (scale > 0) {
    const float cx = frame.landmarks != nullptr ? 0.5f * static_cast<float>(frame.landmarks->image_width) : 0.0f;
    const float cy = frame.landmarks != nullptr ? 0.5f * static_cast<float>(frame.landmarks->image_height) : 0.0f;
    const float m = options_.vmc_metres_per_model_unit;
    pos[0] = (Finite(s.pose.tx_px, &bad) - cx) / scale * m;
    pos[1] = -(Finite(s.pose.ty_px, &bad) - cy) / scale * m;
    pos[0] = Finite(pos[0], &bad);
    pos[1] = Finite(pos[1], &bad);
  }

  float blend[kNumVmcBlendShapes];
  VmcBlendShapesFrom(s, map_, blend);
  for (float& b : blend) b = Finite(b, &bad);

  OscWriter w(out->data[0], kSafeDatagramBytes);
  w.BeginBundle(osc_sizes::TimeTagFromUnix(frame.unix_time_s));
  // loaded = 1; calibration state 3 (calibrated) or 0; calibration mode 0 (normal);
  // tracking status 1 when this frame was solved, 0 when lost.
  w.BeginMessage("/VMC/Ext/OK");
  w.Int32(1);
  w.Int32(s.calibrated ? 3 : 0);
  w.Int32(0);
  w.Int32(s.valid ? 1 : 0);
  w.EndMessage();
  w.BeginMessage("/VMC/Ext/T");
  w.Float(Finite(static_cast<float>(s.time_s), &bad));
  w.EndMessage();
  w.BeginMessage("/VMC/Ext/Bone/Pos");
  w.String("Head");
  for (float v : {pos[0], pos[1], pos[2], static_cast<float>(q[1]), static_cast<float>(q[2]),
                  static_cast<float>(q[3]), static_cast<float>(q[0])}) {
    w.Float(v);
  }
  w.EndMessage();
  for (int i = 0; i < kNumVmcBlendShapes; ++i) {
    w.BeginMessage("/VMC/Ext/Blend/Val");
    w.String(kVmcBlendShapeNames[i]);
    w.Float(blend[i]);
    w.EndMessage();
  }
  w.BeginMessage("/VMC/Ext/Blend/Apply");
  w.EndMessage();
  w.EndBundle();
  if (!w.complete()) {
    // Unreachable: the bundle is a fixed 640 bytes. Reported, never sent.
    out->Clear();
    return Status::Error(StatusCode::kInternal, "vmc encoder: %s", w.ok() ? "OSC packet left unfinished" : w.error());
  }
  out->size[0] = w.size();
  out->count = 1;
  out->nonfinite_replaced = bad;
  return Status::Ok();
}

}  // namespace myoface::sinks
