#include "myoface/runtime/stream_frame.h"

#include <cstring>

namespace myoface {
namespace {

Status CheckNameList(const char* what, int count, int limit, const char* const* list) {
  if (count < 0 || count > limit) {
    return Status::Error(StatusCode::kInvalidArgument, "%s count %d outside 0..%d (limits.h)", what,
                         count, limit);
  }
  if (count > 0 && list == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "%s: %d names announced but the list is null", what, count);
  }
  for (int i = 0; i < count; ++i) {
    const char* n = list[i];
    if (n == nullptr || n[0] == '\0') {
      return Status::Error(StatusCode::kInvalidArgument, "%s name %d is empty", what, i);
    }
    std::size_t len = std::strlen(n);
    if (len >= static_cast<std::size_t>(kMaxNameBytes)) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "%s name %d (\"%.20s...\") is %zu bytes, limit %d", what, i, n, len,
                           kMaxNameBytes - 1);
    }
    for (std::size_t k = 0; k < len; ++k) {
      unsigned char c = static_cast<unsigned char>(n[k]);
      if (c < 0x20 || c == ',' || c == '"' || c == 0x7f) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "%s name %d (\"%s\") contains a comma, quote or control character",
                             what, i, n);
      }
    }
  }
  return Status::Ok();
}

}  // namespace

Status ValidateStreamNames(const StreamNames& names) {
  MYOFACE_RETURN_IF_ERROR(
      CheckNameList("muscle", names.num_muscles, kMaxMuscles, names.muscle_names));
  MYOFACE_RETURN_IF_ERROR(
      CheckNameList("expression", names.num_expressions, kMaxExpressions, names.expression_names));
  if (names.num_action_units < 0 || names.num_action_units > kMaxActionUnits ||
      (names.num_action_units > 0 && names.au_numbers == nullptr)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "action unit count %d outside 0..%d or list null", names.num_action_units,
                         kMaxActionUnits);
  }
  if (names.rig_name == nullptr ||
      std::strlen(names.rig_name) >= static_cast<std::size_t>(kMaxNameBytes)) {
    return Status::Error(StatusCode::kInvalidArgument, "rig name is null or longer than %d bytes",
                         kMaxNameBytes - 1);
  }
  return Status::Ok();
}

Status ValidateStreamFrame(const StreamFrame& frame, const StreamNames& names) {
  const FaceState* s = frame.state;
  if (s == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "StreamFrame without a FaceState");
  if (s->num_muscles != names.num_muscles) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "FaceState has %d muscles but the sink was initialised with %d names",
                         s->num_muscles, names.num_muscles);
  }
  if (s->num_expressions != names.num_expressions) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "FaceState has %d expressions but the sink was initialised with %d names",
                         s->num_expressions, names.num_expressions);
  }
  if (s->num_action_units < 0 || s->num_action_units > kMaxActionUnits) {
    return Status::Error(StatusCode::kInvalidArgument, "FaceState has %d action units, limit %d",
                         s->num_action_units, kMaxActionUnits);
  }
  if (s->top_expression < -1 || s->top_expression >= s->num_expressions) {
    return Status::Error(StatusCode::kInvalidArgument, "FaceState top_expression %d outside -1..%d",
                         s->top_expression, s->num_expressions - 1);
  }
  if (frame.landmarks != nullptr &&
      (frame.landmarks->count < 0 || frame.landmarks->count > kMaxLandmarks)) {
    return Status::Error(StatusCode::kInvalidArgument, "Landmarks count %d outside 0..%d",
                         frame.landmarks->count, kMaxLandmarks);
  }
  return Status::Ok();
}

}  // namespace myoface
