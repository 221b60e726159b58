#pragma once
// MyofaceDecoder: the receiving side of the `myoface` OSC schema. Input is hostile: every
// datagram's OSC framing is bounds-checked by our own reader (broken framing is a
// kParseError with the reason), type tags must match the schema exactly, counts must fit limits.h
// and no float may be NaN/Inf. Names learnt from /myoface/*_names are kept across datagrams.
#include <cstddef>
#include <cstdint>

#include "myoface/core/face_state.h"
#include "myoface/core/limits.h"
#include "myoface/core/status.h"
#include "myoface/platform/sinks/myoface_schema.h"

namespace myoface::sinks {

/// What one decoded datagram carried.
struct MyofaceDatagram {
  uint64_t timetag = 0;
  // /myoface/frame (always present: every bundle starts with it)
  int32_t sequence = 0;
  int32_t frame = 0;
  double time_s = 0;
  bool success = false;
  int32_t flags = 0;
  int32_t reason = 0;
  /// The main bundle: pose, muscles, expression, au, eyes_jaw all present.
  bool has_state = false;
  float pose[schema::kPoseFloats] = {};
  int num_muscles = 0;
  float muscles[kMaxMuscles] = {};
  int num_expressions = 0;
  float expression_weights[kMaxExpressions] = {};
  char top_label[kMaxNameBytes] = {};
  float top_confidence = 0;
  int num_action_units = 0;
  int32_t au_number[kMaxActionUnits] = {};
  float au_intensity[kMaxActionUnits] = {};
  float eyes_jaw[3] = {};
  /// /myoface/arkit was in the main bundle (senders before it did not send one).
  bool has_arkit = false;
  float arkit[schema::kArkitFloats] = {};
  /// /myoface/eyes (optional: senders before it lack it): [0] left, [1] right; the
  /// pupil's image position is not streamed (pupil_found stays false).
  bool has_eyes = false;
  EyeState eyes[2];
  /// A names chunk was in this datagram.
  bool has_names = false;
  /// A landmark chunk: points [landmark_first, landmark_first + landmark_n) of landmark_total.
  bool has_landmarks = false;
  int landmark_first = 0, landmark_n = 0, landmark_total = 0;
  float landmark_x[kMaxLandmarks] = {}, landmark_y[kMaxLandmarks] = {},
        landmark_conf[kMaxLandmarks] = {};
  /// Messages with an address this decoder does not know (skipped, for forward compatibility).
  int unknown_messages = 0;

  /// Fills a FaceState from the main bundle (pose, muscles, weights, AUs, eyes/jaw, top
  /// expression found by label among `expression_names`, -1 for "neutral").
  void ToFaceState(FaceState* out, const char (*expression_names)[kMaxNameBytes],
                   int num_names) const;
};

/// Stateful decoder (keeps the names).
class MyofaceDecoder {
 public:
  /// Decodes one datagram into *out. kParseError with the reason on malformed input.
  Status Decode(const uint8_t* data, std::size_t size, MyofaceDatagram* out);

  /// Names received so far (entries not yet received are "").
  int num_muscle_names() const { return num_muscle_names_; }
  int num_expression_names() const { return num_expression_names_; }
  const char* muscle_name(int i) const { return muscle_names_[i]; }
  const char* expression_name(int i) const { return expression_names_[i]; }
  const char (*expression_names() const)[kMaxNameBytes] { return expression_names_; }
  /// True when every muscle and expression name announced has arrived.
  bool names_complete() const;

 private:
  int num_muscle_names_ = 0;
  int num_expression_names_ = 0;
  char muscle_names_[kMaxMuscles][kMaxNameBytes] = {};
  char expression_names_[kMaxExpressions][kMaxNameBytes] = {};
  bool muscle_have_[kMaxMuscles] = {};
  bool expression_have_[kMaxExpressions] = {};
};

}  // namespace myoface::sinks
