#pragma once
// FaceState: everything the solver computes for one frame; what the sinks stream.
#include <cstdint>

#include "myoface/core/limits.h"

namespace myoface {

/// Why a frame was not solved (FaceState::valid == false).
enum class InvalidReason : uint8_t {
  kNone = 0,
  kNoFace,               ///< The detector found no face.
  kNonFiniteLandmarks,   ///< NaN/Inf coordinates among the required points.
  kTooFewLandmarks,      ///< Fewer valid points than the pose + contraction fit needs.
  kDegenerateLandmarks,  ///< All points (nearly) coincide, or the face has zero size.
  kCountMismatch,        ///< The landmark count does not match the rig's feature points.
  kSolverFailed,         ///< The numerics did not produce a finite answer.
};

/// Short fixed name of an InvalidReason ("none", "no face", ...).
const char* InvalidReasonName(InvalidReason r);

/// Head pose: weak-perspective camera u = scale * R(2x3) * X + t.
struct HeadPose {
  float quat_wxyz[4] = {1, 0, 0,
                        0};  ///< Rotation model->camera (camera: x right, y down, z forward).
  float yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  float tx_px = 0, ty_px = 0;  ///< Image position of the model origin, pixels.
  float scale = 0;             ///< Pixels per model unit.
};

/// Which neutral face the displacements are measured from.
enum class NeutralSource : uint8_t {
  kModel = 0,   ///< The rig's own neutral (identity not separated by calibration).
  kAutomatic,   ///< A running estimate of this person's neutral from the least expressive frames.
  kCalibrated,  ///< The person's calibrated neutral (--calibrate-neutral, a calibration file).
};

/// One eye as the image shows it (subject's left or right).
struct EyeState {
  float openness = 1;        ///< 0 closed .. 1 open, normalised to the person's own range.
  bool pupil_found = false;  ///< pupil_x/y_px were found in this frame's image.
  float pupil_x_px = 0, pupil_y_px = 0;  ///< Pupil centre, image pixels (origin top-left).
  bool gaze_valid = false;               ///< False while the lid is closed or no pupil was found.
  float gaze_yaw_deg = 0;    ///< Relative to the head; + = the eye turns to the subject's left.
  float gaze_pitch_deg = 0;  ///< Relative to the head; + = the eye turns up.
};

/// The solver's output for one frame.
struct FaceState {
  uint64_t frame = 0;
  double time_s = 0;
  bool valid = false;    ///< This frame was solved.
  bool holding = false;  ///< Values are the last valid state (decaying), not this frame's.
  InvalidReason reason = InvalidReason::kNone;
  bool calibrated = false;  ///< Displacements are from the person's calibrated neutral.
  NeutralSource neutral_source = NeutralSource::kModel;  ///< kCalibrated iff calibrated.
  /// kAutomatic: 0..1, the share of the pool filled times the share of its offset from the
  /// rig's neutral that the pool supports (docs/solver.md, "Automatic neutral"); else 0 / 1.
  float neutral_confidence = 0;

  HeadPose pose;
  float residual_px = 0;  ///< RMS landmark reprojection error.

  int num_muscles = 0;
  float contraction[kMaxMuscles] = {};  ///< Rig order, each within its range.

  int num_expressions = 0;                        ///< Rig expression order.
  float expression_weight[kMaxExpressions] = {};  ///< >= 0, sum <= 1; neutral = 1 - sum.
  int top_expression = -1;                        ///< Index into expressions, -1 = neutral.
  float top_confidence = 0;

  int num_action_units = 0;
  int au_number[kMaxActionUnits] = {};       ///< FACS AU numbers (1, 2, 4, ...).
  float au_intensity[kMaxActionUnits] = {};  ///< 0..1.

  float eye_closure_left = 0;  ///< 0 open .. 1 closed (subject's left).
  float eye_closure_right = 0;
  float jaw_open = 0;            ///< 0 closed .. 1 fully open.
  EyeState eye_left, eye_right;  ///< Subject's left / right eye (openness, pupil, gaze).
};

}  // namespace myoface
