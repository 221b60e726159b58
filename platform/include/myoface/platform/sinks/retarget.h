#pragma once
// Retargeting: what each kind of receiver gets, computed once per frame from FaceState
// (and the rig's muscle names and ranges). Encoders only serialise these values.
//   - ARKit-52 ("Perfect Sync") blend shapes from the muscles, the eyes and the jaw;
//   - VRM 0.x presets and VRM 1.0 expressions (emotions, visemes, blinks, look);
//   - OpenSeeFace's 14 features and its eye-open values, in OpenSeeFace's conventions;
//   - the head and eye rotations in Unity's frame (VMC bones).
// The mapping tables and their reasons are in docs/protocol.md ("Retargeting").
#include <cstdint>

#include "myoface/core/status.h"
#include "myoface/runtime/frame_stage.h"
#include "myoface/runtime/stream_frame.h"

namespace myoface::sinks {

/// ARKit's 52 blend shapes, in Apple's ARFaceAnchor.BlendShapeLocation order. "Left" is
/// the subject's left, as ARKit defines it.
enum ArkitShape : int {
  kEyeBlinkLeft = 0,
  kEyeLookDownLeft,
  kEyeLookInLeft,
  kEyeLookOutLeft,
  kEyeLookUpLeft,
  kEyeSquintLeft,
  kEyeWideLeft,
  kEyeBlinkRight,
  kEyeLookDownRight,
  kEyeLookInRight,
  kEyeLookOutRight,
  kEyeLookUpRight,
  kEyeSquintRight,
  kEyeWideRight,
  kJawForward,
  kJawLeft,
  kJawRight,
  kJawOpen,
  kMouthClose,
  kMouthFunnel,
  kMouthPucker,
  kMouthLeft,
  kMouthRight,
  kMouthSmileLeft,
  kMouthSmileRight,
  kMouthFrownLeft,
  kMouthFrownRight,
  kMouthDimpleLeft,
  kMouthDimpleRight,
  kMouthStretchLeft,
  kMouthStretchRight,
  kMouthRollLower,
  kMouthRollUpper,
  kMouthShrugLower,
  kMouthShrugUpper,
  kMouthPressLeft,
  kMouthPressRight,
  kMouthLowerDownLeft,
  kMouthLowerDownRight,
  kMouthUpperUpLeft,
  kMouthUpperUpRight,
  kBrowDownLeft,
  kBrowDownRight,
  kBrowInnerUp,
  kBrowOuterUpLeft,
  kBrowOuterUpRight,
  kCheekPuff,
  kCheekSquintLeft,
  kCheekSquintRight,
  kNoseSneerLeft,
  kNoseSneerRight,
  kTongueOut,
  kNumArkitShapes
};
/// Apple's names ("eyeBlinkLeft", ..., "tongueOut"), in ArkitShape order.
extern const char* const kArkitShapeNames[kNumArkitShapes];
/// Whether the mapping has a source for shape s at all (39 of 52; the other 13 have no
/// muscle, AU or eye signal behind them and are never estimated, whatever the rig).
bool ArkitMapped(int s);

/// VRM 0.x BlendShapePreset names we drive, in the order the VMC encoder sends them.
/// ("Surprised" is not a VRM 0.x preset; Neutral carries no signal and is not sent.)
constexpr int kNumVrm0Shapes = 16;
extern const char* const kVrm0ShapeNames[kNumVrm0Shapes];
/// VRM 1.0 expression preset names, same meanings and order (+ "surprised" at the end).
constexpr int kNumVrm1Shapes = 17;
extern const char* const kVrm1ShapeNames[kNumVrm1Shapes];

/// Which name set a VMC receiver's avatar uses.
enum class VmcNames : uint8_t { kVrm0 = 0, kVrm1, kArkit };
/// "vrm0", "vrm1", "arkit".
const char* VmcNamesName(VmcNames n);
/// Parses "vrm0" / "vrm1" / "arkit"; false if unknown.
bool ParseVmcNames(const char* name, VmcNames* out);

/// OpenSeeFace's 14 features, wire order (see openseeface_packet.h for the indices).
constexpr int kNumOsfFeatures = 14;

/// Everything the receivers get for one frame. All values finite.
struct ReceiverValues {
  float arkit[kNumArkitShapes] = {};  ///< 0..1; 0 where not estimated (see estimated()).
  float vrm0[kNumVrm0Shapes] = {};    ///< 0..1, kVrm0ShapeNames order.
  float vrm1[kNumVrm1Shapes] = {};    ///< 0..1, kVrm1ShapeNames order.
  /// OpenSeeFace features, its own conventions: eyes -1 closed .. 0 usual .. + wider;
  /// the others about -1..1 around the usual face.
  float osf_features[kNumOsfFeatures] = {};
  float eye_open_left = 1, eye_open_right = 1;  ///< 0 closed .. 1 open (subject's sides).
  /// Head rotation relative to the frontal pose, in the avatar's Unity frame (x the
  /// avatar's right, y up, z the avatar's forward; the avatar mirrors nothing: the
  /// subject turning to their left turns the avatar to its left). Quaternion x, y, z, w.
  float head_unity_xyzw[4] = {0, 0, 0, 1};
  /// Eye rotations relative to the head, same frame; identity without gaze.
  float eye_left_unity_xyzw[4] = {0, 0, 0, 1};
  float eye_right_unity_xyzw[4] = {0, 0, 0, 1};
  bool gaze_valid = false;  ///< At least one eye has a gaze this frame.
};

/// Computes ReceiverValues. Init finds the muscles by name once (prepare phase);
/// Compute runs per frame, allocates nothing, and never yields NaN/Inf.
class Retargeter {
 public:
  /// Keeps the names; looks up the muscles the mappings use (absent ones leave their
  /// shapes unestimated). Ranges come from names.muscle_range_lo/hi (required when the
  /// rig has muscles: the normalised contraction is (c - rest) / (hi - rest)).
  Status Init(const StreamNames& names);
  void Compute(const FaceState& state, ReceiverValues* out) const;
  /// Whether ARKit shape `s` has a source in this rig (false: always 0).
  bool estimated(int s) const { return s >= 0 && s < kNumArkitShapes && arkit_source_ok_[s]; }

 private:
  /// Facial signals (a muscle per side, else its AU) the tables in retarget.cpp use.
  static constexpr int kMaxSignals = 32;
  float SignalValue(const FaceState& s, int signal) const;  ///< 0..1
  StreamNames names_;
  int16_t signal_muscle_[kMaxSignals] = {};
  bool signal_ok_[kMaxSignals] = {};
  bool arkit_source_ok_[kNumArkitShapes] = {};
  int joy_ = -1, angry_ = -1, sorrow_ = -1, fun_ = -1, surprised_ = -1;  ///< Rig expressions.
};

/// The values for `frame`: frame.receiver when the caller computed them once for all
/// sinks, else computed into *scratch with `fallback`.
const ReceiverValues& ReceiverValuesOf(const StreamFrame& frame, const Retargeter& fallback,
                                       ReceiverValues* scratch);

/// The retargeting as a stage of the frame pipeline: computes ReceiverValues once per
/// frame and points StreamFrame::receiver at them, so every network sink serialises the
/// same values without computing them again.
class RetargetStage final : public FrameStage {
 public:
  /// See Retargeter::Init.
  Status Init(const StreamNames& names) { return retargeter_.Init(names); }
  void Process(StreamFrame* frame) override {
    retargeter_.Compute(*frame->state, &values_);
    frame->receiver = &values_;
  }

 private:
  Retargeter retargeter_;
  ReceiverValues values_;
};

}  // namespace myoface::sinks
