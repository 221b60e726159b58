// Decoder of the `myoface` OSC schema. Structure first (osc_reader checks the whole
// datagram's framing before anything is decoded), then the schema: exact type tags,
// counts, finite floats.
#include "myoface/platform/sinks/myoface_decoder.h"

#include <cmath>
#include <cstring>

#include "osc_reader.h"

namespace myoface::sinks {
namespace {

#define BAD(...) Status::Error(StatusCode::kParseError, __VA_ARGS__)

/// True if every tag in [tags, tags+n) is `c`.
bool AllTags(const char* tags, std::size_t n, char c) {
  for (std::size_t i = 0; i < n; ++i) {
    if (tags[i] != c) return false;
  }
  return true;
}

/// Copies an OSC string argument into a fixed buffer; false if it does not fit.
bool CopyName(const char* s, char* out, std::size_t capacity) {
  const std::size_t len = std::strlen(s);
  if (len + 1 > capacity) return false;
  std::memcpy(out, s, len + 1);
  return true;
}

/// An argument read failed (unreachable once the type tags were checked; kept explicit).
Status ArgError(const OscArgReader& it, const char* address) {
  return BAD("myoface: %s: %s", address, it.error() != nullptr ? it.error() : "bad argument");
}

Status ReadInt(OscArgReader& it, int32_t* v, const char* address) {
  return it.Int32(v) ? Status::Ok() : ArgError(it, address);
}

/// Reads `n` float arguments into out, rejecting non-finite values.
Status ReadFloats(OscArgReader& it, int n, float* out, const char* address) {
  for (int i = 0; i < n; ++i) {
    float v = 0;
    if (!it.Float(&v)) return ArgError(it, address);
    if (!std::isfinite(v)) return BAD("myoface: %s argument %d is not finite", address, i);
    out[i] = v;
  }
  return Status::Ok();
}

Status DecodeNames(const OscMessage& m, int limit, char (*names)[kMaxNameBytes], bool* have,
                   int* num_names) {
  const char* address = m.address;
  const char* tags = m.tags;
  const std::size_t ntags = m.num_tags;
  if (ntags < 2 || tags[0] != 'i' || tags[1] != 'i' || !AllTags(tags + 2, ntags - 2, 's')) {
    return BAD("myoface: %s type tags \",%.80s\" are not ,ii s...", address, tags);
  }
  OscArgReader it(m);
  int32_t first = 0, total = 0;
  MYOFACE_RETURN_IF_ERROR(ReadInt(it, &first, address));
  MYOFACE_RETURN_IF_ERROR(ReadInt(it, &total, address));
  const int n = static_cast<int>(ntags - 2);
  if (total < 0 || total > limit) return BAD("myoface: %s announces %d names", address, total);
  if (first < 0 || first > total || n > total - first) {
    return Status::Error(StatusCode::kParseError, "myoface: %s chunk [%d, %d) outside 0..%d",
                         address, first, first + n, total);
  }
  if (total != *num_names) {  // a new name list (rig changed): forget the old one
    for (int i = 0; i < limit; ++i) {
      names[i][0] = '\0';
      have[i] = false;
    }
    *num_names = total;
  }
  for (int i = 0; i < n; ++i) {
    const char* name = "";
    if (!it.String(&name)) return ArgError(it, address);
    if (!CopyName(name, names[first + i], kMaxNameBytes)) {
      return Status::Error(StatusCode::kParseError, "myoface: %s name %d is longer than %d bytes",
                           address, first + i, kMaxNameBytes - 1);
    }
    have[first + i] = true;
  }
  return Status::Ok();
}

}  // namespace

void MyofaceDatagram::ToFaceState(FaceState* s, const char (*expression_names)[kMaxNameBytes],
                                  int num_names) const {
  *s = FaceState{};
  s->frame = static_cast<uint64_t>(frame);
  s->time_s = time_s;
  s->valid = success;
  s->holding = (flags & schema::kFlagHolding) != 0;
  s->calibrated = (flags & schema::kFlagCalibrated) != 0;
  s->neutral_source = s->calibrated                             ? NeutralSource::kCalibrated
                      : (flags & schema::kFlagAutoNeutral) != 0 ? NeutralSource::kAutomatic
                                                                : NeutralSource::kModel;
  s->reason = static_cast<InvalidReason>(reason);
  s->pose.yaw_deg = pose[0];
  s->pose.pitch_deg = pose[1];
  s->pose.roll_deg = pose[2];
  s->pose.tx_px = pose[3];
  s->pose.ty_px = pose[4];
  s->pose.scale = pose[5];
  for (int i = 0; i < 4; ++i) s->pose.quat_wxyz[i] = pose[6 + i];
  s->residual_px = pose[10];
  s->num_muscles = num_muscles;
  for (int i = 0; i < num_muscles; ++i) s->contraction[i] = muscles[i];
  s->num_expressions = num_expressions;
  for (int i = 0; i < num_expressions; ++i) s->expression_weight[i] = expression_weights[i];
  s->top_expression = -1;
  for (int i = 0; i < num_names && expression_names != nullptr; ++i) {
    if (std::strcmp(expression_names[i], top_label) == 0) s->top_expression = i;
  }
  s->top_confidence = top_confidence;
  s->num_action_units = num_action_units;
  for (int i = 0; i < num_action_units; ++i) {
    s->au_number[i] = au_number[i];
    s->au_intensity[i] = au_intensity[i];
  }
  s->eye_closure_left = eyes_jaw[0];
  s->eye_closure_right = eyes_jaw[1];
  s->jaw_open = eyes_jaw[2];
  if (has_eyes) {
    s->eye_left = eyes[0];
    s->eye_right = eyes[1];
  }
}

bool MyofaceDecoder::names_complete() const {
  for (int i = 0; i < num_muscle_names_; ++i) {
    if (!muscle_have_[i]) return false;
  }
  for (int i = 0; i < num_expression_names_; ++i) {
    if (!expression_have_[i]) return false;
  }
  return true;
}

Status MyofaceDecoder::Decode(const uint8_t* data, std::size_t size, MyofaceDatagram* out) {
  *out = MyofaceDatagram{};
  if (data == nullptr || size == 0) return BAD("myoface: empty datagram");
  if (size % 4 != 0 || size > 65536) {
    return Status::Error(StatusCode::kParseError,
                         "myoface: datagram size %zu is not a multiple of 4 "
                         "(or above 64 KiB)",
                         size);
  }
  // The whole datagram's framing first (nested bundles are rejected below, so one level
  // is enough), so the name tables are never half-updated from a broken datagram.
  const char* why = "";
  if (!CheckOscPacket(data, size, 1, &why)) return BAD("myoface: malformed OSC: %s", why);
  if (!IsOscBundle(data, size))
    return BAD("myoface: datagram is a bare message, expected a bundle");
  OscBundleReader bundle;
  if (!bundle.Open(data, size)) return BAD("myoface: malformed OSC: %s", bundle.error());
  out->timetag = bundle.timetag();
  bool seen_frame = false;
  int main_parts = 0;  // pose, muscles, expression, au, eyes_jaw
  const uint8_t* el = nullptr;
  std::size_t el_size = 0;
  while (bundle.Next(&el, &el_size)) {
    if (IsOscBundle(el, el_size)) return BAD("myoface: nested bundle");
    OscMessage m;
    if (!ParseOscMessage(el, el_size, &m, &why)) return BAD("myoface: malformed OSC: %s", why);
    const char* address = m.address;
    const char* tags = m.tags;
    const std::size_t ntags = m.num_tags;
    OscArgReader it(m);
    if (!seen_frame) {
      if (std::strcmp(address, schema::kFrame) != 0) {
        return BAD("myoface: first message is %s, expected /myoface/frame", address);
      }
      if (std::strcmp(tags, "iidiii") != 0) {
        return BAD("myoface: /myoface/frame type tags \",%s\" are not ,iidiii", tags);
      }
      int32_t seq = 0, frame = 0, success = 0, flags = 0, reason = 0;
      double time_s = 0;
      if (!it.Int32(&seq) || !it.Int32(&frame) || !it.Double(&time_s) || !it.Int32(&success) ||
          !it.Int32(&flags) || !it.Int32(&reason)) {
        return ArgError(it, address);
      }
      out->sequence = seq;
      out->frame = frame;
      out->time_s = time_s;
      out->flags = flags;
      out->reason = reason;
      if (!std::isfinite(out->time_s)) return BAD("myoface: /myoface/frame time is not finite");
      if (success != 0 && success != 1)
        return BAD("myoface: /myoface/frame success %d is not 0/1", static_cast<int>(success));
      out->success = success == 1;
      seen_frame = true;
      continue;
    }
    if (std::strcmp(address, schema::kPose) == 0) {
      if (ntags != schema::kPoseFloats || !AllTags(tags, ntags, 'f')) {
        return BAD("myoface: /myoface/pose type tags \",%s\" are not 11 floats", tags);
      }
      MYOFACE_RETURN_IF_ERROR(ReadFloats(it, schema::kPoseFloats, out->pose, address));
      ++main_parts;
    } else if (std::strcmp(address, schema::kMuscles) == 0) {
      if (ntags > static_cast<std::size_t>(kMaxMuscles) || !AllTags(tags, ntags, 'f')) {
        return BAD("myoface: /myoface/muscles needs at most 64 floats, got \",%.80s\"", tags);
      }
      out->num_muscles = static_cast<int>(ntags);
      MYOFACE_RETURN_IF_ERROR(ReadFloats(it, out->num_muscles, out->muscles, address));
      ++main_parts;
    } else if (std::strcmp(address, schema::kExpression) == 0) {
      if (ntags < 2 || ntags - 2 > static_cast<std::size_t>(kMaxExpressions) ||
          !AllTags(tags, ntags - 2, 'f') || tags[ntags - 2] != 's' || tags[ntags - 1] != 'f') {
        return BAD("myoface: /myoface/expression type tags \",%.80s\" are not ,f...sf", tags);
      }
      out->num_expressions = static_cast<int>(ntags - 2);
      MYOFACE_RETURN_IF_ERROR(
          ReadFloats(it, out->num_expressions, out->expression_weights, address));
      const char* label = "";
      if (!it.String(&label)) return ArgError(it, address);
      if (!CopyName(label, out->top_label, kMaxNameBytes)) {
        return BAD("myoface: /myoface/expression label is too long");
      }
      MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &out->top_confidence, address));
      ++main_parts;
    } else if (std::strcmp(address, schema::kAu) == 0) {
      if (ntags % 2 != 0 || ntags / 2 > static_cast<std::size_t>(kMaxActionUnits)) {
        return BAD("myoface: /myoface/au type tags \",%.80s\" are not up to 32 (i f) pairs", tags);
      }
      for (std::size_t i = 0; i < ntags; i += 2) {
        if (tags[i] != 'i' || tags[i + 1] != 'f') {
          return BAD("myoface: /myoface/au type tags \",%.80s\" are not (i f) pairs", tags);
        }
      }
      out->num_action_units = static_cast<int>(ntags / 2);
      for (int i = 0; i < out->num_action_units; ++i) {
        int32_t au = 0;
        MYOFACE_RETURN_IF_ERROR(ReadInt(it, &au, address));
        out->au_number[i] = au;
        MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &out->au_intensity[i], address));
      }
      ++main_parts;
    } else if (std::strcmp(address, schema::kEyesJaw) == 0) {
      if (std::strcmp(tags, "fff") != 0)
        return BAD("myoface: /myoface/eyes_jaw type tags \",%s\" are not ,fff", tags);
      MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 3, out->eyes_jaw, address));
      ++main_parts;
    } else if (std::strcmp(address, schema::kArkit) == 0) {
      if (ntags != static_cast<std::size_t>(schema::kArkitFloats) || !AllTags(tags, ntags, 'f'))
        return BAD("myoface: /myoface/arkit type tags \",%.60s\" are not %d floats", tags,
                   schema::kArkitFloats);
      MYOFACE_RETURN_IF_ERROR(ReadFloats(it, schema::kArkitFloats, out->arkit, address));
      out->has_arkit = true;
    } else if (std::strcmp(address, schema::kEyes) == 0) {
      if (std::strcmp(tags, schema::kEyesTags) != 0) {
        return BAD("myoface: /myoface/eyes type tags \",%.40s\" are not ,%s", tags,
                   schema::kEyesTags);
      }
      for (EyeState& e : out->eyes) {
        int32_t valid = 0;
        e = EyeState();
        MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &e.openness, address));
        MYOFACE_RETURN_IF_ERROR(ReadInt(it, &valid, address));
        MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &e.gaze_yaw_deg, address));
        MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &e.gaze_pitch_deg, address));
        if (valid != 0 && valid != 1) {
          return BAD("myoface: /myoface/eyes gaze_valid %d is not 0 or 1", static_cast<int>(valid));
        }
        e.gaze_valid = valid == 1;
      }
      out->has_eyes = true;
    } else if (std::strcmp(address, schema::kMuscleNames) == 0) {
      MYOFACE_RETURN_IF_ERROR(
          DecodeNames(m, kMaxMuscles, muscle_names_, muscle_have_, &num_muscle_names_));
      out->has_names = true;
    } else if (std::strcmp(address, schema::kExpressionNames) == 0) {
      MYOFACE_RETURN_IF_ERROR(DecodeNames(m, kMaxExpressions, expression_names_, expression_have_,
                                          &num_expression_names_));
      out->has_names = true;
    } else if (std::strcmp(address, schema::kLandmarks) == 0) {
      if (ntags < 2 || tags[0] != 'i' || tags[1] != 'i' || (ntags - 2) % 3 != 0 ||
          !AllTags(tags + 2, ntags - 2, 'f')) {
        return BAD("myoface: /myoface/landmarks type tags \",%.80s\" are not ,ii (fff)...", tags);
      }
      int32_t first = 0, total = 0;
      MYOFACE_RETURN_IF_ERROR(ReadInt(it, &first, address));
      MYOFACE_RETURN_IF_ERROR(ReadInt(it, &total, address));
      const int n = static_cast<int>((ntags - 2) / 3);
      if (total < 0 || total > kMaxLandmarks || first < 0 || first > total || n > total - first) {
        return Status::Error(StatusCode::kParseError,
                             "myoface: /myoface/landmarks chunk [%d, %d) of %d "
                             "outside 0..%d",
                             static_cast<int>(first), static_cast<int>(first) + n,
                             static_cast<int>(total), kMaxLandmarks);
      }
      for (int k = first; k < first + n; ++k) {
        MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &out->landmark_x[k], address));
        MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &out->landmark_y[k], address));
        MYOFACE_RETURN_IF_ERROR(ReadFloats(it, 1, &out->landmark_conf[k], address));
      }
      out->has_landmarks = true;
      out->landmark_first = first;
      out->landmark_n = n;
      out->landmark_total = total;
    } else {
      ++out->unknown_messages;
    }
  }
  if (bundle.error() != nullptr) return BAD("myoface: malformed OSC: %s", bundle.error());
  if (!seen_frame) return BAD("myoface: empty bundle (no /myoface/frame)");
  if (main_parts != 0 && main_parts != 5) {
    return BAD("myoface: frame bundle has %d of the 5 state messages", main_parts);
  }
  out->has_state = main_parts == 5;
  return Status::Ok();
}

}  // namespace myoface::sinks
