// MPEG-4 FAP writer (ASCII .fap). FAP numbers below are the standard's (ISO/IEC 14496-2
// Annex C): e.g. 3 open_jaw, 12/13 raise_l/r_cornerlip, 19-22 eyelids, 31-36 eyebrows,
// 48-50 head pitch/yaw/roll, 53/54 stretch_l/r_cornerlip_o, 59/60 raise_l/r_cornerlip_o.
#include "myoface/platform/sinks/fap_writer.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "finite_value.h"
#include "myoface/core/ibug68.h"
#include "myoface/core/math_constants.h"

namespace myoface::sinks {
namespace {

/// iBUG-68 indices (subject's left = image right = the 42-47 eye, 22-26 brow, 54 corner).
constexpr int kChin = 8;
constexpr int kBrowInnerL = 22, kBrowMidL = 24, kBrowOuterL = 26;
constexpr int kBrowInnerR = 21, kBrowMidR = 19, kBrowOuterR = 17;
constexpr int kCornerOuterL = 54, kCornerOuterR = 48;
constexpr int kCornerInnerL = 64, kCornerInnerR = 60;
constexpr int kLidUpperL[2] = {43, 44}, kLidLowerL[2] = {46, 47};
constexpr int kLidUpperR[2] = {37, 38}, kLidLowerR[2] = {40, 41};
static_assert(kIbugBrowLeft.contains(kBrowInnerL) && kIbugBrowLeft.contains(kBrowOuterL) &&
                  kIbugBrowRight.contains(kBrowInnerR) && kIbugBrowRight.contains(kBrowOuterR) &&
                  kIbugMouthOuter.contains(kCornerOuterL) &&
                  kIbugMouthInner.contains(kCornerInnerR) && kIbugEyeLeft.contains(kLidLowerL[1]) &&
                  kIbugEyeRight.contains(kLidUpperR[0]) && kIbugJaw.contains(kChin),
              "the FAP points sit in the iBUG ranges their names say");
float Dist(const float a[3], const float b[3], int axis) { return std::fabs(a[axis] - b[axis]); }

}  // namespace

Status FapUnitsFromFdp(const FdpPoints& f, FapUnits* u) {
  struct Unit {
    const char* name;
    float d;
    float* out;
  };
  FapUnits r;
  const Unit units[] = {{"ES (|3.5.x - 3.6.x|)", Dist(f.p3_5, f.p3_6, 0), &r.es},
                        {"ENS (|3.5.y - 9.15.y|)", Dist(f.p3_5, f.p9_15, 1), &r.ens},
                        {"MNS (|9.15.y - 2.2.y|)", Dist(f.p9_15, f.p2_2, 1), &r.mns},
                        {"MW (|8.3.x - 8.4.x|)", Dist(f.p8_3, f.p8_4, 0), &r.mw},
                        {"IRISD (|3.1.y - 3.3.y|)", Dist(f.p3_1, f.p3_3, 1), &r.irisd}};
  for (const Unit& x : units) {
    if (!(x.d > 0) || !std::isfinite(x.d)) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "FAP units: %s is %g; check the rig's FDP points", x.name,
                           static_cast<double>(x.d));
    }
    *x.out = x.d / 1024.0f;
  }
  *u = r;
  return Status::Ok();
}

Status FapWriter::Open(const char* path, const FapConfig& config, LogFn log, void* log_ctx) {
  MYOFACE_RETURN_IF_ERROR(FapUnitsFromFdp(config.fdp, &units_));
  if (!(config.frame_rate > 0) || !std::isfinite(config.frame_rate)) {
    return Status::Error(StatusCode::kInvalidArgument, "FAP: frame rate %g must be > 0",
                         static_cast<double>(config.frame_rate));
  }
  const char* name = config.name != nullptr && config.name[0] != '\0' ? config.name : "myoface";
  std::size_t n = std::strlen(name);
  if (n >= sizeof name_)
    return Status::Error(StatusCode::kInvalidArgument, "FAP: name longer than 63 bytes");
  for (std::size_t i = 0; i < n; ++i) {
    name_[i] = (name[i] == ' ' || name[i] == '\t' || name[i] == '\n') ? '_' : name[i];  // one token
  }
  name_[n] = '\0';
  config_ = config;
  have_neutral_ = config.neutral_points3d != nullptr;
  if (have_neutral_) std::memcpy(neutral_, config.neutral_points3d, sizeof neutral_);
  frames_ = 0;
  MYOFACE_RETURN_IF_ERROR(file_.Open(path, "fap", log, log_ctx));
  // The frame count is unknown until Close: leave a fixed-width field to overwrite.
  int len = std::snprintf(line_, sizeof line_, "2.1 %s %g ", name_,
                          static_cast<double>(config.frame_rate));
  header_count_offset_ = static_cast<std::size_t>(len);
  len += std::snprintf(line_ + len, sizeof line_ - static_cast<std::size_t>(len), "%-10u\n", 0u);
  file_.Append(line_, static_cast<std::size_t>(len));
  // On disk at once: a run killed at any moment leaves a file that starts with a header
  // (count 0 until Close() writes the real one over it).
  file_.Flush();
  // A second stop signal's emergency flush writes the count too (the header is 1 unit).
  if (file_.seekable()) file_.SetCountField(header_count_offset_, 10, 1);
  return Status::Ok();
}

void FapWriter::ComputeFaps(const StreamFrame& frame, bool mask[kNumFaps],
                            int value[kNumFaps]) const {
  for (int i = 0; i < kNumFaps; ++i) {
    mask[i] = false;
    value[i] = 0;
  }
  if (frame.state == nullptr || !frame.state->valid) return;
  const FaceState& s = *frame.state;
  auto set = [&](int fap, double v) {
    if (!std::isfinite(v) || std::fabs(v) > 1e9)
      return;  // never write garbage; leave it masked off
    mask[fap - 1] = true;
    value[fap - 1] = static_cast<int>(std::lround(v));
  };
  // Head rotation, in angle units of 1e-5 rad, with the solver's signs.
  set(48, s.pose.pitch_deg * kDegToRad / FapUnits::kAngleUnitRad);
  set(49, s.pose.yaw_deg * kDegToRad / FapUnits::kAngleUnitRad);
  set(50, s.pose.roll_deg * kDegToRad / FapUnits::kAngleUnitRad);

  const float* p = frame.points3d_model;
  if (p != nullptr && have_neutral_) {
    // Displacement of iBUG point k from the neutral rig along `axis`, in model units.
    auto d = [&](int k, int axis) {
      return static_cast<double>(p[k * 3 + axis]) - neutral_[k * 3 + axis];
    };
    auto d2 = [&](const int k[2], int axis) { return 0.5 * (d(k[0], axis) + d(k[1], axis)); };
    set(3, -d(kChin, 1) / units_.mns);          // open_jaw: chin down
    set(6, d(kCornerInnerL, 0) / units_.mw);    // stretch_l_cornerlip: outwards (+x)
    set(7, -d(kCornerInnerR, 0) / units_.mw);   // stretch_r_cornerlip: outwards (-x)
    set(12, d(kCornerInnerL, 1) / units_.mns);  // raise_l_cornerlip: up
    set(13, d(kCornerInnerR, 1) / units_.mns);
    set(19, -d2(kLidUpperL, 1) / units_.irisd);  // close_t_l_eyelid: down
    set(20, -d2(kLidUpperR, 1) / units_.irisd);
    set(21, d2(kLidLowerL, 1) / units_.irisd);  // close_b_l_eyelid: up
    set(22, d2(kLidLowerR, 1) / units_.irisd);
    set(31, d(kBrowInnerL, 1) / units_.ens);  // raise_l_i_eyebrow: up
    set(32, d(kBrowInnerR, 1) / units_.ens);
    set(33, d(kBrowMidL, 1) / units_.ens);
    set(34, d(kBrowMidR, 1) / units_.ens);
    set(35, d(kBrowOuterL, 1) / units_.ens);
    set(36, d(kBrowOuterR, 1) / units_.ens);
    set(53, d(kCornerOuterL, 0) / units_.mw);  // stretch_l_cornerlip_o
    set(54, -d(kCornerOuterR, 0) / units_.mw);
    set(59, d(kCornerOuterL, 1) / units_.mns);  // raise_l_cornerlip_o
    set(60, d(kCornerOuterR, 1) / units_.mns);
  } else {
    // No rig geometry: the top eyelids from the solver's closure (1 = lid lowered by one
    // iris diameter = 1024 IRISD), the rest stays masked off.
    set(19, Clamp(s.eye_closure_left, 0.0f, 1.0f) * 1024.0);
    set(20, Clamp(s.eye_closure_right, 0.0f, 1.0f) * 1024.0);
  }
}

void FapWriter::Write(const StreamFrame& frame) {
  if (!file_.is_open()) return;
  bool mask[kNumFaps];
  int value[kNumFaps];
  ComputeFaps(frame, mask, value);
  std::size_t len = 0;
  for (int i = 0; i < kNumFaps; ++i) {
    line_[len++] = mask[i] ? '1' : '0';
    line_[len++] = i + 1 < kNumFaps ? ' ' : '\n';
  }
  // Values line: frame number (counted from 0 in this file), then the masked values. The
  // two lines are one Append, so the file holds whole frames only (record_file.h).
  len += static_cast<std::size_t>(std::snprintf(line_ + len, sizeof line_ - len, "%llu",
                                                static_cast<unsigned long long>(frames_)));
  for (int i = 0; i < kNumFaps; ++i) {
    if (mask[i])
      len +=
          static_cast<std::size_t>(std::snprintf(line_ + len, sizeof line_ - len, " %d", value[i]));
  }
  line_[len++] = '\n';
  file_.Append(line_, len);
  ++frames_;
}

Status FapWriter::Close() {
  if (!file_.is_open()) return Status::Ok();
  // The frames the file holds: after a write failure, fewer than were written.
  file_.Flush();
  const uint64_t held = file_.units_written() > 0 ? file_.units_written() - 1 : 0;
  char count[16];
  int n = std::snprintf(count, sizeof count, "%-10llu", static_cast<unsigned long long>(held));
  // On a pipe (--fap -) the header keeps the count it was opened with: nothing can go back.
  if (file_.seekable()) file_.WriteAt(header_count_offset_, count, static_cast<std::size_t>(n));
  return file_.Close();
}

Status FapWriter::Flush() { return FlushRecord(&file_, name()); }

Status FapWriter::Consume(const StreamFrame& frame) {
  if (frame.state == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "fap: a frame without a FaceState");
  Write(frame);
  return Status::Ok();
}

SinkCounters FapWriter::counters() const { return RecordCounters(frames_, file_.stats()); }

void FapWriter::PrintSummary(std::FILE* out) const {
  PrintRecordSummary(out, name(), frames_, file_.stats());
}

}  // namespace myoface::sinks
