#pragma once
// StreamFrame and StreamNames: the read-only view every FrameSink (frame_sink.h) consumes
// for one frame. Non-owning pointers: the frame loop owns the FaceState, Landmarks, image
// and the deformed rig, the sinks only read them during the call, so nothing is copied
// or allocated.
#include <cstdint>

#include "myoface/core/face_state.h"
#include "myoface/core/ibug68.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"
#include "myoface/runtime/gray_view.h"

namespace myoface {

namespace sinks {
// What the receivers get (platform/sinks/retarget.h): computed once per frame by the
// retargeter for every network sink; opaque at this level.
struct ReceiverValues;
}  // namespace sinks

/// Number of iBUG-68 points the 3D landmark array carries.
constexpr int kNum3dLandmarks = kIbugPoints;

/// Names that describe the columns of a FaceState, from the rig, given once at sink init.
/// Arrays of NUL-terminated C strings owned by the caller; they must outlive the sink.
struct StreamNames {
  const char* rig_name = "";
  int num_muscles = 0;
  const char* const* muscle_names = nullptr;  ///< [num_muscles], rig order.
  int num_expressions = 0;
  const char* const* expression_names = nullptr;  ///< [num_expressions], rig order.
  /// Optional: the FACS numbers of the rig's action units (CSV columns AU<nn>); when 0,
  /// the CSV writer takes them from the first frame's FaceState.
  int num_action_units = 0;
  const int* au_numbers = nullptr;  ///< [num_action_units]
  /// Optional: each muscle's contraction range [lo, hi], rig order (the retargeting
  /// normalises by them; without them it falls back to the action-unit intensities).
  const float* muscle_range_lo = nullptr;  ///< [num_muscles]
  const float* muscle_range_hi = nullptr;  ///< [num_muscles]
};

/// One frame as the sinks see it.
struct StreamFrame {
  const FaceState* state = nullptr;      ///< Required.
  const Landmarks* landmarks = nullptr;  ///< Optional (null: no landmark data sent).
  /// Optional: the 68 iBUG points on the deformed rig, pose-free model coordinates
  /// (x right, y up, z towards the viewer, model units), xyz[k*3 + a]; null if unknown.
  const float* points3d_model = nullptr;
  /// Wall-clock capture time, seconds since the Unix epoch, for OSC timetags; 0 sends
  /// the OSC "immediately" timetag instead.
  double unix_time_s = 0;
  /// Optional: what the receivers get (retarget.h), computed once for all sinks of this
  /// frame; null makes each encoder compute it itself.
  const sinks::ReceiverValues* receiver = nullptr;
  /// Optional: the image the landmarks were found on (null for landmark-file input);
  /// valid during the call only.
  const GrayView* image = nullptr;
  /// Optional: the deformed rig, xyz per vertex [num_vertices * 3], model coordinates.
  const float* deformed_xyz = nullptr;
  int num_vertices = 0;
  /// When the frame was captured, on the steady clock of NowSeconds()-style timers
  /// (seconds; 0 = unknown): a sink that reports latency measures from here.
  double capture_time_s = 0;
  /// A neutral calibration in progress: frames it still has to collect (0 = none).
  int calibration_frames_left = 0;
};

/// Checks StreamNames against the fixed capacities: counts within limits.h, no null or
/// over-long (>= kMaxNameBytes) name, no name containing ',' or a control character
/// (they would break CSV headers). The message names the offending entry.
Status ValidateStreamNames(const StreamNames& names);

/// Checks that a frame fits the names given at init: state present, its muscle and
/// expression counts equal to the names', action-unit count within kMaxActionUnits.
Status ValidateStreamFrame(const StreamFrame& frame, const StreamNames& names);

}  // namespace myoface
