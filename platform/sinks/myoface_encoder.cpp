// The `myoface` OSC schema encoder. Sizes are planned with osc_sizes.h before anything is
// written, so chunks fill a datagram without overflowing it; OscWriter still checks every
// write and an overflow (a planning bug) fails the frame instead of sending it.
#include "myoface/platform/sinks/myoface_encoder.h"

#include <cmath>
#include <initializer_list>

#include "finite_value.h"
#include "myoface/platform/sinks/myoface_schema.h"
#include "myoface/runtime/rig.h"
#include "osc_sizes.h"
#include "osc_writer.h"

namespace myoface::sinks {
namespace {

namespace sz = osc_sizes;

std::size_t FrameMessageBytes() { return sz::Message(schema::kFrame, 6, 4 + 4 + 8 + 4 + 4 + 4); }

/// Writes /myoface/frame: sequence, frame number (low 31 bits), time (s), success, flags, reason.
void WriteFrameMessage(OscWriter& w, uint32_t seq, const FaceState& s, int32_t flags,
                       int* nonfinite) {
  w.BeginMessage(schema::kFrame);
  w.Int32(static_cast<int32_t>(seq & 0x7fffffffu));
  w.Int32(static_cast<int32_t>(s.frame & 0x7fffffffu));
  w.Double(Finite(s.time_s, nonfinite));
  w.Int32(s.valid ? 1 : 0);
  w.Int32(flags);
  w.Int32(static_cast<int32_t>(s.reason));
  w.EndMessage();
}

/// The end of one datagram: the writer must have produced a complete packet.
Status Finish(const OscWriter& w, DatagramBatch* out) {
  if (!w.complete()) {
    // Unreachable when the size plan is right; reported, never sent.
    out->Clear();
    return Status::Error(StatusCode::kInternal, "myoface encoder: %s",
                         w.ok() ? "OSC packet left unfinished" : w.error());
  }
  out->size[out->count++] = w.size();
  return Status::Ok();
}

int32_t FlagsOf(const StreamFrame& f, bool sanitised) {
  const FaceState& s = *f.state;
  int32_t flags = 0;
  if (s.holding) flags |= schema::kFlagHolding;
  if (s.calibrated) flags |= schema::kFlagCalibrated;
  if (s.neutral_source == NeutralSource::kAutomatic) flags |= schema::kFlagAutoNeutral;
  if (f.landmarks != nullptr && f.landmarks->tracked) flags |= schema::kFlagTracked;
  if (sanitised) flags |= schema::kFlagSanitised;
  return flags;
}

/// Non-finite values the main bundle would carry (counted before writing so the
/// sanitised flag can go into /myoface/frame, the first message).
int CountNonFiniteMain(const FaceState& s) {
  int n = 0;
  auto chk = [&n](float v) { n += std::isfinite(v) ? 0 : 1; };
  if (!std::isfinite(s.time_s)) ++n;
  chk(s.pose.yaw_deg);
  chk(s.pose.pitch_deg);
  chk(s.pose.roll_deg);
  chk(s.pose.tx_px);
  chk(s.pose.ty_px);
  chk(s.pose.scale);
  for (float q : s.pose.quat_wxyz) chk(q);
  chk(s.residual_px);
  for (int i = 0; i < s.num_muscles; ++i) chk(s.contraction[i]);
  for (int i = 0; i < s.num_expressions; ++i) chk(s.expression_weight[i]);
  chk(s.top_confidence);
  for (int i = 0; i < s.num_action_units; ++i) chk(s.au_intensity[i]);
  chk(s.eye_closure_left);
  chk(s.eye_closure_right);
  chk(s.jaw_open);
  for (const EyeState* e : {&s.eye_left, &s.eye_right}) {
    chk(e->openness);
    if (e->gaze_valid) {
      chk(e->gaze_yaw_deg);
      chk(e->gaze_pitch_deg);
    }
  }
  return n;
}

/// Writes /myoface/<x>_names chunks starting at name `first`; returns the next index.
int WriteNamesChunk(OscWriter& w, const char* address, int total, const char* const* list,
                    int first, std::size_t budget) {
  std::size_t args = 8;
  int end = first;
  while (end < total) {
    std::size_t next = sz::Message(address, 2 + (end - first + 1), args + sz::String(list[end]));
    if (next > budget) break;
    args += sz::String(list[end]);
    ++end;
  }
  w.BeginMessage(address);
  w.Int32(first);
  w.Int32(total);
  for (int i = first; i < end; ++i) w.String(list[i]);
  w.EndMessage();
  return end;
}

}  // namespace

Status MyofaceEncoder::Init(const StreamNames& names, const EncoderOptions& options) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  if (options.names_every_n_frames < 0) {
    return Status::Error(StatusCode::kInvalidArgument, "names_every_n_frames %d is negative",
                         options.names_every_n_frames);
  }
  MYOFACE_RETURN_IF_ERROR(retarget_.Init(names));
  if (options.normalised_contractions) {
    if (names.muscle_range_lo == nullptr || names.muscle_range_hi == nullptr)
      return Status::Error(StatusCode::kInvalidArgument,
                           "normalised contractions need the muscles' ranges in StreamNames");
    for (int i = 0; i < names.num_muscles; ++i) {
      if (!std::isfinite(names.muscle_range_lo[i]) || !std::isfinite(names.muscle_range_hi[i]))
        return Status::Error(StatusCode::kInvalidArgument, "muscle %s: a non-finite range",
                             names.muscle_names[i]);
      far_[i] = ContractionFarBound(names.muscle_range_lo[i], names.muscle_range_hi[i]);
    }
  }
  names_ = names;
  options_ = options;
  sequence_ = 0;
  return Status::Ok();
}

Status MyofaceEncoder::Encode(const StreamFrame& frame, DatagramBatch* out) {
  out->Clear();
  MYOFACE_RETURN_IF_ERROR(ValidateStreamFrame(frame, names_));
  const FaceState& s = *frame.state;
  const uint32_t seq = sequence_++;
  const uint64_t tt = sz::TimeTagFromUnix(frame.unix_time_s);
  const char* top_label =
      s.top_expression >= 0 ? names_.expression_names[s.top_expression] : "neutral";
  int bad = 0;
  const int main_bad = CountNonFiniteMain(s);
  // The normalised bit is a property of the stream: every /myoface/frame carries it.
  const int32_t normalised = options_.normalised_contractions ? schema::kFlagNormalised : 0;
  const int32_t main_flags = FlagsOf(frame, main_bad > 0) | normalised;
  const int32_t plain_flags = FlagsOf(frame, false) | normalised;
  {
    // 1. Names first (so a receiver knows the columns before the values), on the first
    // frame and every N frames: as many chunks as needed.
    const bool names_due =
        seq == 0 || (options_.names_every_n_frames > 0 &&
                     seq % static_cast<uint32_t>(options_.names_every_n_frames) == 0);
    if (names_due) {
      struct List {
        const char* address;
        int total;
        const char* const* names;
      };
      const List lists[2] = {
          {schema::kMuscleNames, names_.num_muscles, names_.muscle_names},
          {schema::kExpressionNames, names_.num_expressions, names_.expression_names}};
      for (const List& l : lists) {
        int next = 0;
        do {
          if (out->count >= kMaxDatagramsPerFrame) {
            return Status::Error(StatusCode::kInternal,
                                 "myoface encoder: names need more than %d datagrams",
                                 kMaxDatagramsPerFrame);
          }
          OscWriter w(out->data[out->count], kSafeDatagramBytes);
          w.BeginBundle(tt);
          WriteFrameMessage(w, seq, s, plain_flags, &bad);
          std::size_t used =
              sz::kBundleHeader + sz::kElementPrefix + FrameMessageBytes() + sz::kElementPrefix;
          next = WriteNamesChunk(w, l.address, l.total, l.names, next, kSafeDatagramBytes - used);
          w.EndBundle();
          MYOFACE_RETURN_IF_ERROR(Finish(w, out));
        } while (next < l.total);
      }
    }
    // 2. The main bundle. Its worst case (64 muscles, 16 expressions, 32 AUs, a 47-byte
    // label, the 52 ARKit values, the eyes) is 1 392 bytes, under kSafeDatagramBytes: never split.
    {
      OscWriter w(out->data[out->count], kSafeDatagramBytes);
      w.BeginBundle(tt);
      WriteFrameMessage(w, seq, s, main_flags, &bad);
      const HeadPose& q = s.pose;
      w.BeginMessage(schema::kPose);
      for (float v : {q.yaw_deg, q.pitch_deg, q.roll_deg, q.tx_px, q.ty_px, q.scale, q.quat_wxyz[0],
                      q.quat_wxyz[1], q.quat_wxyz[2], q.quat_wxyz[3], s.residual_px}) {
        w.Float(Finite(v, &bad));
      }
      w.EndMessage();
      w.BeginMessage(schema::kMuscles);
      for (int i = 0; i < s.num_muscles; ++i) {
        const float c =
            options_.normalised_contractions ? s.contraction[i] / far_[i] : s.contraction[i];
        w.Float(Finite(c, &bad));
      }
      w.EndMessage();
      w.BeginMessage(schema::kExpression);
      for (int i = 0; i < s.num_expressions; ++i) w.Float(Finite(s.expression_weight[i], &bad));
      w.String(top_label);
      w.Float(Finite(s.top_confidence, &bad));
      w.EndMessage();
      w.BeginMessage(schema::kAu);
      for (int i = 0; i < s.num_action_units; ++i) {
        w.Int32(s.au_number[i]);
        w.Float(Finite(s.au_intensity[i], &bad));
      }
      w.EndMessage();
      // ARKit-52 from the retargeting (already finite: never sanitised here). Not last:
      // a bundle cut before its final message must lose part of the state (rejected).
      const ReceiverValues& rv = ReceiverValuesOf(frame, retarget_, &values_);
      w.BeginMessage(schema::kArkit);
      for (float v : rv.arkit) w.Float(v);
      w.EndMessage();
      // Eyes: openness and gaze per eye; a gaze that is not valid goes out as 0 with its
      // flag 0. (The pupils' pixel positions would not fit under kSafeDatagramBytes: they
      // are in the CSV record and the preview.) Before eyes_jaw, so a cut bundle loses state.
      w.BeginMessage(schema::kEyes);
      for (const EyeState* e : {&s.eye_left, &s.eye_right}) {
        w.Float(Finite(e->openness, &bad));
        w.Int32(e->gaze_valid ? 1 : 0);
        w.Float(e->gaze_valid ? Finite(e->gaze_yaw_deg, &bad) : 0.0f);
        w.Float(e->gaze_valid ? Finite(e->gaze_pitch_deg, &bad) : 0.0f);
      }
      w.EndMessage();
      w.BeginMessage(schema::kEyesJaw);
      w.Float(Finite(s.eye_closure_left, &bad));
      w.Float(Finite(s.eye_closure_right, &bad));
      w.Float(Finite(s.jaw_open, &bad));
      w.EndMessage();
      w.EndBundle();
      MYOFACE_RETURN_IF_ERROR(Finish(w, out));
    }
    // 3. Landmarks: (x px, y px, confidence) triples, chunked. A missing point (NaN or
    // confidence 0) goes out as (0, 0, 0): that is the convention, not a sanitisation.
    if (options_.send_landmarks && frame.landmarks != nullptr) {
      const Landmarks& lm = *frame.landmarks;
      const std::size_t fixed =
          sz::kBundleHeader + sz::kElementPrefix + FrameMessageBytes() + sz::kElementPrefix;
      int first = 0;
      do {
        if (out->count >= kMaxDatagramsPerFrame) {
          return Status::Error(StatusCode::kInternal,
                               "myoface encoder: landmarks need more than %d datagrams",
                               kMaxDatagramsPerFrame);
        }
        int n = 0;
        while (first + n < lm.count &&
               fixed + sz::Message(schema::kLandmarks, 2 + 3 * (n + 1), 8 + 12 * (n + 1)) <=
                   kSafeDatagramBytes) {
          ++n;
        }
        OscWriter w(out->data[out->count], kSafeDatagramBytes);
        w.BeginBundle(tt);
        WriteFrameMessage(w, seq, s, plain_flags, &bad);
        w.BeginMessage(schema::kLandmarks);
        w.Int32(first);
        w.Int32(lm.count);
        for (int k = first; k < first + n; ++k) {
          const bool present = std::isfinite(lm.x_px[k]) && std::isfinite(lm.y_px[k]) &&
                               std::isfinite(lm.confidence[k]) && lm.confidence[k] > 0;
          w.Float(present ? lm.x_px[k] : 0.0f);
          w.Float(present ? lm.y_px[k] : 0.0f);
          w.Float(present ? lm.confidence[k] : 0.0f);
        }
        w.EndMessage();
        w.EndBundle();
        MYOFACE_RETURN_IF_ERROR(Finish(w, out));
        first += n;
      } while (first < lm.count);
    }
  }
  // `bad` counts the main bundle's values plus repeats of time_s in the extra bundles.
  out->nonfinite_replaced = main_bad;
  (void)bad;
  return Status::Ok();
}

}  // namespace myoface::sinks
