#include "myoface/solver/person_calibration.h"

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

// Text format, version 1 (one record per line, '#' starts a comment line):
//   myoface-calibration 1
//   points <L>
//   muscles <M>
//   neutral_frames <N>           (present iff the neutral is calibrated)
//   offset <k> <dx> <dy> <dz>    (L lines, k = 0..L-1, model units)
//   gain <m> <g>                 (M lines iff gains were fitted)
//   end

namespace myoface {
namespace {

// Appends printf output to buf at *pos, failing when it would not fit.
bool Append(char* buf, std::size_t capacity, std::size_t* pos, const char* fmt, ...)
    __attribute__((format(printf, 4, 5)));
bool Append(char* buf, std::size_t capacity, std::size_t* pos, const char* fmt, ...) {
  if (*pos >= capacity) return false;
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf + *pos, capacity - *pos, fmt, ap);
  va_end(ap);
  if (n < 0 || static_cast<std::size_t>(n) >= capacity - *pos) return false;
  *pos += static_cast<std::size_t>(n);
  return true;
}

// A line of the input split into at most kMaxTokens whitespace-separated tokens.
constexpr int kMaxTokens = 6;
constexpr std::size_t kMaxLine = 256;
struct Line {
  char text[kMaxLine];
  char* tok[kMaxTokens];
  int count = 0;
};

bool ParseInt(const char* s, long lo, long hi, int* out) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<int>(v);
  return true;
}

bool ParseFloat(const char* s, float* out) {
  errno = 0;
  char* end = nullptr;
  const float v = std::strtof(s, &end);
  if (errno != 0 || end == s || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

Status SerializeCalibration(const PersonCalibration& cal, char* buf, std::size_t capacity,
                            std::size_t* length) {
  if (buf == nullptr || length == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "calibration: null output buffer");
  }
  if (cal.num_points < 0 || cal.num_points > kMaxLandmarks || cal.num_muscles < 0 ||
      cal.num_muscles > kMaxMuscles) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "calibration: points %d / muscles %d outside limits (%d / %d)",
                         cal.num_points, cal.num_muscles, kMaxLandmarks, kMaxMuscles);
  }
  std::size_t pos = 0;
  bool ok = Append(buf, capacity, &pos, "myoface-calibration 1\npoints %d\nmuscles %d\n",
                   cal.num_points, cal.num_muscles);
  if (cal.has_neutral) {
    ok = ok && Append(buf, capacity, &pos, "neutral_frames %d\n", cal.neutral_frames);
    for (int k = 0; ok && k < cal.num_points; ++k) {
      const float* o = cal.neutral_offset + 3 * k;
      ok = Append(buf, capacity, &pos, "offset %d %.9g %.9g %.9g\n", k, o[0], o[1], o[2]);
    }
  }
  if (cal.has_gains) {
    for (int m = 0; ok && m < cal.num_muscles; ++m) {
      ok = Append(buf, capacity, &pos, "gain %d %.9g\n", m, cal.gain[m]);
    }
  }
  ok = ok && Append(buf, capacity, &pos, "end\n");
  if (!ok) {
    return Status::Error(StatusCode::kOutOfMemory,
                         "calibration: text does not fit in %zu bytes (need up to %zu)", capacity,
                         kMaxCalibrationTextBytes);
  }
  *length = pos;
  return Status::Ok();
}

Status ParseCalibration(const char* text, std::size_t length, PersonCalibration* cal_out) {
  if (text == nullptr || cal_out == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "calibration: null argument");
  }
  PersonCalibration cal;
  bool seen_header = false, seen_points = false, seen_muscles = false, seen_end = false;
  bool offset_seen[kMaxLandmarks] = {};
  bool gain_seen[kMaxMuscles] = {};
  int offsets = 0, gains = 0;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < length && !seen_end) {
    ++line_no;
    std::size_t end = pos;
    while (end < length && text[end] != '\n') ++end;
    const std::size_t n = end - pos;
    if (n >= kMaxLine) {
      return Status::Error(StatusCode::kParseError, "calibration line %d: longer than %zu bytes",
                           line_no, kMaxLine - 1);
    }
    Line line;
    std::memcpy(line.text, text + pos, n);
    line.text[n] = '\0';
    pos = end + 1;
    for (char* p = line.text; *p != '\0';) {
      while (*p == ' ' || *p == '\t' || *p == '\r') *p++ = '\0';
      if (*p == '\0') break;
      if (line.count == kMaxTokens) {
        return Status::Error(StatusCode::kParseError, "calibration line %d: too many fields",
                             line_no);
      }
      line.tok[line.count++] = p;
      while (*p != '\0' && *p != ' ' && *p != '\t' && *p != '\r') ++p;
    }
    if (line.count == 0 || line.tok[0][0] == '#') continue;
    const char* key = line.tok[0];
    auto want = [&](int fields) { return line.count == fields; };
    if (!seen_header) {
      if (std::strcmp(key, "myoface-calibration") != 0 || !want(2) ||
          std::strcmp(line.tok[1], "1") != 0) {
        return Status::Error(StatusCode::kParseError,
                             "calibration line %d: expected header 'myoface-calibration 1'",
                             line_no);
      }
      seen_header = true;
    } else if (std::strcmp(key, "points") == 0 && want(2)) {
      if (!ParseInt(line.tok[1], 0, kMaxLandmarks, &cal.num_points)) {
        return Status::Error(StatusCode::kParseError,
                             "calibration line %d: points '%s' not an integer in 0..%d", line_no,
                             line.tok[1], kMaxLandmarks);
      }
      seen_points = true;
    } else if (std::strcmp(key, "muscles") == 0 && want(2)) {
      if (!ParseInt(line.tok[1], 0, kMaxMuscles, &cal.num_muscles)) {
        return Status::Error(StatusCode::kParseError,
                             "calibration line %d: muscles '%s' not an integer in 0..%d", line_no,
                             line.tok[1], kMaxMuscles);
      }
      seen_muscles = true;
    } else if (std::strcmp(key, "neutral_frames") == 0 && want(2)) {
      if (!ParseInt(line.tok[1], 1, 1000000, &cal.neutral_frames)) {
        return Status::Error(StatusCode::kParseError,
                             "calibration line %d: neutral_frames '%s' not a positive integer",
                             line_no, line.tok[1]);
      }
      cal.has_neutral = true;
    } else if (std::strcmp(key, "offset") == 0 && want(5)) {
      int k = 0;
      if (!seen_points || !ParseInt(line.tok[1], 0, cal.num_points - 1, &k)) {
        return Status::Error(StatusCode::kParseError,
                             "calibration line %d: offset index '%s' not in 0..points-1 (%d)",
                             line_no, line.tok[1], cal.num_points - 1);
      }
      if (offset_seen[k]) {
        return Status::Error(StatusCode::kParseError, "calibration line %d: offset %d repeated",
                             line_no, k);
      }
      for (int a = 0; a < 3; ++a) {
        if (!ParseFloat(line.tok[2 + a], &cal.neutral_offset[3 * k + a])) {
          return Status::Error(StatusCode::kParseError,
                               "calibration line %d: offset %d value '%s' not a finite number",
                               line_no, k, line.tok[2 + a]);
        }
      }
      offset_seen[k] = true;
      ++offsets;
    } else if (std::strcmp(key, "gain") == 0 && want(3)) {
      int m = 0;
      if (!seen_muscles || !ParseInt(line.tok[1], 0, cal.num_muscles - 1, &m)) {
        return Status::Error(StatusCode::kParseError,
                             "calibration line %d: gain index '%s' not in 0..muscles-1 (%d)",
                             line_no, line.tok[1], cal.num_muscles - 1);
      }
      if (gain_seen[m]) {
        return Status::Error(StatusCode::kParseError, "calibration line %d: gain %d repeated",
                             line_no, m);
      }
      if (!ParseFloat(line.tok[2], &cal.gain[m]) || !(cal.gain[m] > 0.0f)) {
        return Status::Error(StatusCode::kParseError,
                             "calibration line %d: gain %d value '%s' not a positive number",
                             line_no, m, line.tok[2]);
      }
      gain_seen[m] = true;
      ++gains;
    } else if (std::strcmp(key, "end") == 0 && want(1)) {
      seen_end = true;
    } else {
      return Status::Error(StatusCode::kParseError,
                           "calibration line %d: unknown record '%s' or wrong field count (%d)",
                           line_no, key, line.count);
    }
  }
  if (!seen_header || !seen_points || !seen_muscles || !seen_end) {
    return Status::Error(StatusCode::kParseError, "calibration: missing %s",
                         !seen_header    ? "header"
                         : !seen_points  ? "'points'"
                         : !seen_muscles ? "'muscles'"
                                         : "'end'");
  }
  if (cal.has_neutral && offsets != cal.num_points) {
    return Status::Error(StatusCode::kParseError, "calibration: %d offset lines for %d points",
                         offsets, cal.num_points);
  }
  if (!cal.has_neutral && offsets != 0) {
    return Status::Error(StatusCode::kParseError,
                         "calibration: offset lines without 'neutral_frames'");
  }
  if (gains != 0 && gains != cal.num_muscles) {
    return Status::Error(StatusCode::kParseError, "calibration: %d gain lines for %d muscles",
                         gains, cal.num_muscles);
  }
  cal.has_gains = gains > 0;
  if (!cal.has_gains) {
    for (int m = 0; m < kMaxMuscles; ++m) cal.gain[m] = 1.0f;
  }
  *cal_out = cal;
  return Status::Ok();
}

}  // namespace myoface
