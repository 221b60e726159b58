// The VMC protocol encoder (performer -> marionette): serialises ReceiverValues into
// /VMC/Ext/* bundles of at most kSafeDatagramBytes each.
#include "myoface/platform/sinks/vmc_encoder.h"

#include <cmath>

#include "finite_value.h"
#include "osc_sizes.h"
#include "osc_writer.h"

namespace myoface::sinks {
namespace {

// Bytes of one /VMC/Ext/Blend/Val message inside a bundle.
std::size_t BlendValBytes(const char* name) {
  return osc_sizes::kElementPrefix +
         osc_sizes::Message("/VMC/Ext/Blend/Val", 2, osc_sizes::String(name) + 4);
}

void BonePos(OscWriter* w, const char* address, const char* name, const float pos[3],
             const float q[4]) {
  w->BeginMessage(address);
  w->String(name);
  for (int i = 0; i < 3; ++i) w->Float(pos[i]);
  for (int i = 0; i < 4; ++i) w->Float(q[i]);
  w->EndMessage();
}

}  // namespace

Status VmcEncoder::Init(const StreamNames& names, const EncoderOptions& options) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  if (!(options.vmc_metres_per_model_unit > 0) ||
      !std::isfinite(options.vmc_metres_per_model_unit)) {
    return Status::Error(StatusCode::kInvalidArgument, "vmc_metres_per_model_unit %g must be > 0",
                         static_cast<double>(options.vmc_metres_per_model_unit));
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(options.vmc_head_local_position[i]) ||
        !std::isfinite(options.vmc_eye_local_position[i])) {
      return Status::Error(StatusCode::kInvalidArgument, "vmc bone local positions must be finite");
    }
  }
  MYOFACE_RETURN_IF_ERROR(retarget_.Init(names));
  names_ = names;
  options_ = options;
  return Status::Ok();
}

Status VmcEncoder::Encode(const StreamFrame& frame, DatagramBatch* out) {
  out->Clear();
  MYOFACE_RETURN_IF_ERROR(ValidateStreamFrame(frame, names_));
  const FaceState& s = *frame.state;
  const ReceiverValues& v = ReceiverValuesOf(frame, retarget_, &values_);
  int bad = 0;

  const char* const* names = kVrm0ShapeNames;
  const float* values = v.vrm0;
  int count = kNumVrm0Shapes;
  if (options_.vmc_names == VmcNames::kVrm1) {
    names = kVrm1ShapeNames, values = v.vrm1, count = kNumVrm1Shapes;
  } else if (options_.vmc_names == VmcNames::kArkit) {
    names = kArkitShapeNames, values = v.arkit, count = kNumArkitShapes;
  }

  // Root position (optional): the model origin's offset from the image centre in model
  // units (pixels / scale), y up, in metres; depth unknown under weak perspective (0).
  float root[3] = {0, 0, 0};
  const float scale = Finite(s.pose.scale, &bad);
  if (options_.vmc_root_position && scale > 0 && frame.landmarks != nullptr) {
    const float cx = 0.5f * static_cast<float>(frame.landmarks->image_width);
    const float cy = 0.5f * static_cast<float>(frame.landmarks->image_height);
    const float m = options_.vmc_metres_per_model_unit;
    // The avatar faces the camera: the subject's left (image right) is the avatar's left,
    // -x in its Unity frame.
    root[0] = Finite(-(Finite(s.pose.tx_px, &bad) - cx) / scale * m, &bad);
    root[1] = Finite(-(Finite(s.pose.ty_px, &bad) - cy) / scale * m, &bad);
  }
  const float identity[4] = {0, 0, 0, 1};
  const float* eye_pos = options_.vmc_eye_local_position;
  const float left_eye_pos[3] = {-eye_pos[0], eye_pos[1], eye_pos[2]};

  const uint64_t tag = osc_sizes::TimeTagFromUnix(frame.unix_time_s);
  int next = 0;  // next blend value to write
  while (true) {
    if (out->count >= kMaxDatagramsPerFrame) {
      out->Clear();
      return Status::Error(StatusCode::kInternal, "vmc encoder: frame needs more than %d datagrams",
                           kMaxDatagramsPerFrame);
    }
    uint8_t* buf = out->data[out->count];
    OscWriter w(buf, kSafeDatagramBytes);
    w.BeginBundle(tag);
    std::size_t used = osc_sizes::kBundleHeader;
    if (out->count == 0) {
      // loaded = 1; calibration state 3 (calibrated) or 0; mode 0 (normal); tracking 1
      // when this frame was solved, 0 when lost.
      w.BeginMessage("/VMC/Ext/OK");
      w.Int32(1);
      w.Int32(s.calibrated ? 3 : 0);
      w.Int32(0);
      w.Int32(s.valid ? 1 : 0);
      w.EndMessage();
      w.BeginMessage("/VMC/Ext/T");
      w.Float(Finite(static_cast<float>(s.time_s), &bad));
      w.EndMessage();
      if (options_.vmc_root_position) BonePos(&w, "/VMC/Ext/Root/Pos", "root", root, identity);
      BonePos(&w, "/VMC/Ext/Bone/Pos", "Head", options_.vmc_head_local_position, v.head_unity_xyzw);
      if (v.gaze_valid) {
        BonePos(&w, "/VMC/Ext/Bone/Pos", "LeftEye", left_eye_pos, v.eye_left_unity_xyzw);
        BonePos(&w, "/VMC/Ext/Bone/Pos", "RightEye", eye_pos, v.eye_right_unity_xyzw);
      }
      used = w.size();
    }
    const std::size_t apply =
        osc_sizes::kElementPrefix + osc_sizes::Message("/VMC/Ext/Blend/Apply", 0, 0);
    while (next < count && used + BlendValBytes(names[next]) + (next + 1 == count ? apply : 0) <=
                               kSafeDatagramBytes) {
      w.BeginMessage("/VMC/Ext/Blend/Val");
      w.String(names[next]);
      w.Float(Finite(values[next], &bad));
      w.EndMessage();
      used += BlendValBytes(names[next]);
      ++next;
    }
    const bool last = next == count;
    if (last) {
      w.BeginMessage("/VMC/Ext/Blend/Apply");
      w.EndMessage();
    }
    w.EndBundle();
    if (!w.complete()) {
      out->Clear();
      return Status::Error(StatusCode::kInternal, "vmc encoder: %s",
                           w.ok() ? "OSC packet left unfinished" : w.error());
    }
    out->size[out->count] = w.size();
    ++out->count;
    if (last) break;
  }
  out->nonfinite_replaced = bad;
  return Status::Ok();
}

}  // namespace myoface::sinks
