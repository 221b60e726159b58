#pragma once
// PersonCalibration: what the solver learns about one person (the seed paper's §3.4):
// their neutral face as offsets from the model's neutral feature points, and per-muscle
// gains mapping their solved contractions onto the rig's expression vectors. It is a plain
// value; Serialize/Parse turn it into a small text file's contents and back, so solver/
// stays free of file I/O (the tools read and write the file).
#include <cstddef>

#include "myoface/core/limits.h"
#include "myoface/core/status.h"

namespace myoface {

/// One person's calibration for one rig.
struct PersonCalibration {
  int num_points = 0;   ///< Feature points of the rig it was made for.
  int num_muscles = 0;  ///< Muscles of that rig.
  /// True when neutral_offset holds a calibrated neutral.
  bool has_neutral = false;
  /// Person's neutral minus model's neutral, per feature point, model units, [k*3 + a].
  float neutral_offset[kMaxLandmarks * 3] = {};
  /// Number of neutral frames the offsets were the robust mean of.
  int neutral_frames = 0;
  /// True when gain holds fitted gains (else all gains are 1).
  bool has_gains = false;
  /// Output contraction = gain * the contraction that explains the landmarks.
  float gain[kMaxMuscles] = {};
};

/// Bytes that are always enough for SerializeCalibration's output.
constexpr std::size_t kMaxCalibrationTextBytes = 64 + kMaxLandmarks * 64 + kMaxMuscles * 32;

/// Writes `cal` as text ("myoface-calibration 1" header, one record per line) into
/// buf[0..capacity); *length gets the byte count (no NUL counted). Fails if it does not fit.
Status SerializeCalibration(const PersonCalibration& cal, char* buf, std::size_t capacity,
                            std::size_t* length);

/// Parses the text made by SerializeCalibration (bounds-checked; the error names the line
/// and field). `text` need not be NUL-terminated.
Status ParseCalibration(const char* text, std::size_t length, PersonCalibration* cal);

}  // namespace myoface
