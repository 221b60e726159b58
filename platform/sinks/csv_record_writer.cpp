#include "myoface/platform/sinks/csv_record_writer.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <initializer_list>

#include "myoface/platform/sinks/retarget.h"

namespace myoface::sinks {
namespace {

/// Appends printf output at *len; false (and *len unchanged) if it does not fit.
bool Put(char* buf, std::size_t cap, std::size_t* len, const char* fmt, ...)
    __attribute__((format(printf, 4, 5)));
bool Put(char* buf, std::size_t cap, std::size_t* len, const char* fmt, ...) {
  if (*len >= cap) return false;
  va_list ap;
  va_start(ap, fmt);
  int n = std::vsnprintf(buf + *len, cap - *len, fmt, ap);
  va_end(ap);
  if (n < 0 || static_cast<std::size_t>(n) >= cap - *len) return false;
  *len += static_cast<std::size_t>(n);
  return true;
}

/// ",value" with 7 significant digits, or "," alone for a non-finite value.
bool PutFloat(char* buf, std::size_t cap, std::size_t* len, float v) {
  if (!std::isfinite(v)) return Put(buf, cap, len, ",");
  return Put(buf, cap, len, ",%.7g", static_cast<double>(v));
}

}  // namespace

Status CsvRecordWriter::Open(const char* path, const StreamNames& names, LogFn log, void* log_ctx) {
  MYOFACE_RETURN_IF_ERROR(ValidateStreamNames(names));
  names_ = names;
  num_aus_ = names.num_action_units;
  for (int i = 0; i < num_aus_; ++i) au_numbers_[i] = names.au_numbers[i];
  header_written_ = false;
  rows_ = 0;
  return file_.Open(path, "csv record", log, log_ctx);
}

std::size_t CsvRecordWriter::FormatHeader(char* buf, std::size_t cap) const {
  std::size_t len = 0;
  bool ok = Put(buf, cap, &len, "frame,time,success,yaw,pitch,roll,tx,ty,scale");
  for (int i = 0; ok && i < names_.num_muscles; ++i)
    ok = Put(buf, cap, &len, ",%s", names_.muscle_names[i]);
  for (int i = 0; ok && i < names_.num_expressions; ++i) {
    ok = Put(buf, cap, &len, ",expr_%s", names_.expression_names[i]);
  }
  for (int i = 0; ok && i < num_aus_; ++i) ok = Put(buf, cap, &len, ",AU%02d", au_numbers_[i]);
  for (int i = 0; ok && i < kNumArkitShapes; ++i) {
    if (ArkitMapped(i)) ok = Put(buf, cap, &len, ",arkit_%s", kArkitShapeNames[i]);
  }
  // Eyes (subject's left L, right R), as the myoface stream carries them: openness 0..1
  // and gaze relative to the head in degrees (empty while gaze_valid is false).
  for (const char* e : {"L", "R"}) {
    ok = ok && Put(buf, cap, &len, ",eye_open_%s,gaze_yaw_%s,gaze_pitch_%s", e, e, e);
  }
  ok = ok && Put(buf, cap, &len, "\n");
  return ok ? len : 0;
}

std::size_t CsvRecordWriter::FormatRow(const FaceState& s, const float* arkit, char* buf,
                                       std::size_t cap) const {
  std::size_t len = 0;
  bool ok = Put(buf, cap, &len, "%llu", static_cast<unsigned long long>(s.frame));
  ok = ok && (std::isfinite(s.time_s) ? Put(buf, cap, &len, ",%.6f", s.time_s)
                                      : Put(buf, cap, &len, ","));
  ok = ok && Put(buf, cap, &len, ",%d", s.valid ? 1 : 0);
  const float pose[6] = {s.pose.yaw_deg, s.pose.pitch_deg, s.pose.roll_deg,
                         s.pose.tx_px,   s.pose.ty_px,     s.pose.scale};
  for (float v : pose) ok = ok && PutFloat(buf, cap, &len, v);
  for (int i = 0; ok && i < names_.num_muscles; ++i)
    ok = PutFloat(buf, cap, &len, s.contraction[i]);
  for (int i = 0; ok && i < names_.num_expressions; ++i)
    ok = PutFloat(buf, cap, &len, s.expression_weight[i]);
  for (int a = 0; ok && a < num_aus_; ++a) {
    // By AU number, so a state listing its AUs in another order still lands in the right column.
    float v = NAN;
    for (int i = 0; i < s.num_action_units && i < kMaxActionUnits; ++i) {
      if (s.au_number[i] == au_numbers_[a]) v = s.au_intensity[i];
    }
    ok = PutFloat(buf, cap, &len, v);
  }
  for (int i = 0; ok && i < kNumArkitShapes; ++i) {
    if (ArkitMapped(i)) ok = PutFloat(buf, cap, &len, arkit != nullptr ? arkit[i] : NAN);
  }
  for (const EyeState* e : {&s.eye_left, &s.eye_right}) {
    ok = ok && PutFloat(buf, cap, &len, e->openness);
    ok = ok && PutFloat(buf, cap, &len, e->gaze_valid ? e->gaze_yaw_deg : NAN);
    ok = ok && PutFloat(buf, cap, &len, e->gaze_valid ? e->gaze_pitch_deg : NAN);
  }
  ok = ok && Put(buf, cap, &len, "\n");
  return ok ? len : 0;
}

Status CsvRecordWriter::Write(const FaceState& s, const float* arkit) {
  if (!file_.is_open())
    return Status::Error(StatusCode::kInternal, "csv record: Write before Open");
  if (s.num_muscles != names_.num_muscles || s.num_expressions != names_.num_expressions) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "csv record: frame has %d muscles / %d expressions, header has %d / %d",
                         s.num_muscles, s.num_expressions, names_.num_muscles,
                         names_.num_expressions);
  }
  if (!header_written_) {
    if (num_aus_ == 0) {  // AU columns from the first frame
      num_aus_ =
          s.num_action_units < 0
              ? 0
              : (s.num_action_units > kMaxActionUnits ? kMaxActionUnits : s.num_action_units);
      for (int i = 0; i < num_aus_; ++i) au_numbers_[i] = s.au_number[i];
    }
    std::size_t n = FormatHeader(row_, sizeof row_);
    if (n == 0)
      return Status::Error(StatusCode::kOutOfMemory, "csv record: header exceeds %zu bytes",
                           sizeof row_);
    file_.Append(row_, n);
    header_written_ = true;
  }
  std::size_t n = FormatRow(s, arkit, row_, sizeof row_);
  if (n == 0)
    return Status::Error(StatusCode::kOutOfMemory, "csv record: row exceeds %zu bytes",
                         sizeof row_);
  file_.Append(row_, n);
  ++rows_;
  return Status::Ok();
}

Status CsvRecordWriter::Close() { return file_.Close(); }

Status CsvRecordWriter::Flush() { return FlushRecord(&file_, name()); }

Status CsvRecordWriter::Consume(const StreamFrame& frame) {
  if (frame.state == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "record: a frame without a FaceState");
  return Write(*frame.state, frame.receiver != nullptr ? frame.receiver->arkit : nullptr);
}

SinkCounters CsvRecordWriter::counters() const { return RecordCounters(rows_, file_.stats()); }

void CsvRecordWriter::PrintSummary(std::FILE* out) const {
  PrintRecordSummary(out, name(), rows_, file_.stats());
}

}  // namespace myoface::sinks
