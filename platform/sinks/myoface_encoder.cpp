// The `myoface` OSC schema encoder. Sizes are planned with osc_sizes.h before anything is
// written, so oscpack never runs out of buffer (an exception would allocate).
#include "myoface/platform/sinks/myoface_encoder.h"

#include <cmath>

#include <oscpack/osc/OscOutboundPacketStream.h>

#include "finite_value.h"
#include "myoface/platform/sinks/myoface_schema.h"
#include "osc_sizes.h"

namespace myoface::sinks {
namespace {

namespace sz = osc_sizes;

std::size_t FrameMessageBytes() { return sz::Message(schema::kFrame, 6, 4 + 4 + 8 + 4 + 4 + 4); }

/// Writes /myoface/frame: sequence, frame number (low 31 bits), time (s), success, flags, reason.
void WriteFrameMessage(osc::OutboundPacketStream& p, uint32_t seq, const FaceState& s,
                       int32_t flags, int* nonfinite) {
  p << osc::BeginMessage(schema::kFrame) << static_cast<osc::int32>(seq & 0x7fffffffu)
    << static_cast<osc::int32>(s.frame & 0x7fffffffu) << Finite(s.time_s, nonfinite)
    << static_cast<osc::int32>(s.valid ? 1 : 0) << static_cast<osc::int32>(flags)
    << static_cast<osc::int32>(s.reason) << osc::EndMessage;
}

int32_t FlagsOf(const StreamFrame& f, bool sanitised) {
  const FaceState& s = *f.state;
  int32_t flags = 0;
  if (s.holding) flags |= schema::kFlagHolding;
  if (s.calibrated) flags |= schema::kFlagCalibrated;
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
  chk(s.pose.yaw_deg); chk(s.pose.pitch_deg); chk(s.pose.roll_deg);
  chk(s.pose.tx_px); chk(s.pose.ty_px); chk(s.pose.scale);
  for (float q : s.pose.quat_wxyz) chk(q);
  chk(s.residual_px);
  for (int i = 0; i < s.num_muscles; ++i) chk(s.contraction[i]);
  for (int i = 0; i < s.num_expressions; ++i) chk(s.expression_weight[i]);
  chk(s.top_confidence);
  for (int i = 0; i < s.num_action_units; ++i) chk(s.au_intensity[i]);
  chk(s.eye_closure_left); chk(s.eye_closure_right); chk(s.jaw_open);
  return n;
}

/// Writes /myoface/<x>_names chunks starting at name `first`; returns the next index.
int WriteNamesChunk(osc::OutboundPacketStream& p, const char* address, int total,
                    const char* const* list, int first, std::size_t budget) {
  std::size_t args = 8;
  int end = first;
  while (end < total) {
    std::size_t next = sz::Message(address, 2 + (end - first + 1), args + sz::String(list[end]));
    if (next > budget) break;
    args += sz::String(list[end]);
    ++end;
  }
  p << osc::BeginMessage(address) << static_cast<osc::int32>(first) << static_cast<osc::int32>(total);
  for (int i = first; i < end; ++i) p << list[i];
  p << osc::EndMessage;
  return end;
}

}  // namespace

Status MyofaceEncoder::Init(const StreamNames& names, const EncoderOptions& options) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  if (options.names_every_n_frames < 0) {
    return Status::Error(StatusCode::kInvalidArgument, "names_every_n_frames %d is negative",
                         options.names_every_n_frames);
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
  const osc::TimeTag tt(sz::TimeTagFromUnix(frame.unix_time_s));
  const char* top_label =
      s.top_expression >= 0 ? names_.expression_names[s.top_expression] : "neutral";
  int bad = 0;
  const int main_bad = CountNonFiniteMain(s);
  const int32_t main_flags = FlagsOf(frame, main_bad > 0);
  const int32_t plain_flags = FlagsOf(frame, false);
  try {
    // 1. Names first (so a receiver knows the columns before the values), on the first
    // frame and every N frames: as many chunks as needed.
    const bool names_due = seq == 0 || (options_.names_every_n_frames > 0 &&
                                        seq % static_cast<uint32_t>(options_.names_every_n_frames) == 0);
    if (names_due) {
      struct List { const char* address; int total; const char* const* names; };
      const List lists[2] = {{schema::kMuscleNames, names_.num_muscles, names_.muscle_names},
                             {schema::kExpressionNames, names_.num_expressions, names_.expression_names}};
      for (const List& l : lists) {
        int next = 0;
        do {
          if (out->count >= kMaxDatagramsPerFrame) {
            return Status::Error(StatusCode::kInternal, "myoface encoder: names need more than %d datagrams",
                                 kMaxDatagramsPerFrame);
          }
          osc::OutboundPacketStream p(reinterpret_cast<char*>(out->data[out->count]), kSafeDatagramBytes);
          p << osc::BeginBundle(tt);
          WriteFrameMessage(p, seq, s, plain_flags, &bad);
          std::size_t used = sz::kBundleHeader + sz::kElementPrefix + FrameMessageBytes() + sz::kElementPrefix;
          next = WriteNamesChunk(p, l.address, l.total, l.names, next, kSafeDatagramBytes - used);
          p << osc::EndBundle;
          out->size[out->count++] = p.Size();
        } while (next < l.total);
      }
    }
    // 2. The main bundle. Its worst case (64 muscles, 16 expressions, 32 AUs, a 47-byte
    // label) is 1 044 bytes, under kSafeDatagramBytes, so it is never split.
    {
      osc::OutboundPacketStream p(reinterpret_cast<char*>(out->data[out->count]), kSafeDatagramBytes);
      p << osc::BeginBundle(tt);
      WriteFrameMessage(p, seq, s, main_flags, &bad);
      const HeadPose& q = s.pose;
      p << osc::BeginMessage(schema::kPose) << Finite(q.yaw_deg, &bad) << Finite(q.pitch_deg, &bad)
        << Finite(q.roll_deg, &bad) << Finite(q.tx_px, &bad) << Finite(q.ty_px, &bad)
        << Finite(q.scale, &bad) << Finite(q.quat_wxyz[0], &bad) << Finite(q.quat_wxyz[1], &bad)
        << Finite(q.quat_wxyz[2], &bad) << Finite(q.quat_wxyz[3], &bad)
        << Finite(s.residual_px, &bad) << osc::EndMessage;
      p << osc::BeginMessage(schema::kMuscles);
      for (int i = 0; i < s.num_muscles; ++i) p << Finite(s.contraction[i], &bad);
      p << osc::EndMessage;
      p << osc::BeginMessage(schema::kExpression);
      for (int i = 0; i < s.num_expressions; ++i) p << Finite(s.expression_weight[i], &bad);
      p << top_label << Finite(s.top_confidence, &bad) << osc::EndMessage;
      p << osc::BeginMessage(schema::kAu);
      for (int i = 0; i < s.num_action_units; ++i) {
        p << static_cast<osc::int32>(s.au_number[i]) << Finite(s.au_intensity[i], &bad);
      }
      p << osc::EndMessage;
      p << osc::BeginMessage(schema::kEyesJaw) << Finite(s.eye_closure_left, &bad)
        << Finite(s.eye_closure_right, &bad) << Finite(s.jaw_open, &bad) << osc::EndMessage;
      p << osc::EndBundle;
      out->size[out->count++] = p.Size();
    }
    // 3. Landmarks: (x px, y px, confidence) triples, chunked. A missing point (NaN or
    // confidence 0) goes out as (0, 0, 0): that is the convention, not a sanitisation.
    if (options_.send_landmarks && frame.landmarks != nullptr) {
      const Landmarks& lm = *frame.landmarks;
      const std::size_t fixed = sz::kBundleHeader + sz::kElementPrefix + FrameMessageBytes() + sz::kElementPrefix;
      int first = 0;
      do {
        if (out->count >= kMaxDatagramsPerFrame) {
          return Status::Error(StatusCode::kInternal, "myoface encoder: landmarks need more than %d datagrams",
                               kMaxDatagramsPerFrame);
        }
        int n = 0;
        while (first + n < lm.count &&
               fixed + sz::Message(schema::kLandmarks, 2 + 3 * (n + 1), 8 + 12 * (n + 1)) <= kSafeDatagramBytes) {
          ++n;
        }
        osc::OutboundPacketStream p(reinterpret_cast<char*>(out->data[out->count]), kSafeDatagramBytes);
        p << osc::BeginBundle(tt);
        WriteFrameMessage(p, seq, s, plain_flags, &bad);
        p << osc::BeginMessage(schema::kLandmarks) << static_cast<osc::int32>(first)
          << static_cast<osc::int32>(lm.count);
        for (int k = first; k < first + n; ++k) {
          const bool present = std::isfinite(lm.x_px[k]) && std::isfinite(lm.y_px[k]) &&
                               std::isfinite(lm.confidence[k]) && lm.confidence[k] > 0;
          p << (present ? lm.x_px[k] : 0.0f) << (present ? lm.y_px[k] : 0.0f)
            << (present ? lm.confidence[k] : 0.0f);
        }
        p << osc::EndMessage << osc::EndBundle;
        out->size[out->count++] = p.Size();
        first += n;
      } while (first < lm.count);
    }
  } catch (const osc::Exception& e) {
    // Unreachable when the size plan above is right; reported, not thrown on.
    out->Clear();
    return Status::Error(StatusCode::kInternal, "myoface encoder overflowed its datagram: %s", e.what());
  }
  // `bad` counts the main bundle's values plus repeats of time_s in the extra bundles.
  out->nonfinite_replaced = main_bad;
  (void)bad;
  return Status::Ok();
}

}  // namespace myoface::sinks
