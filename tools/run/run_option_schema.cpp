#include "run_option_schema.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <type_traits>

namespace myoface::run {
namespace {

// Accessors made from a pointer to member, so each table row names its field once.
template <auto M>
void* Field(RunOptions& o) {
  return &(o.*M);
}
template <auto M>
int GetChoice(const RunOptions& o) {
  return static_cast<int>(o.*M);
}
template <auto M>
void SetChoice(RunOptions& o, int v) {
  using E = std::remove_reference_t<decltype(o.*M)>;
  o.*M = static_cast<E>(v);
}

// Names in enum order (the enums are 0-based and dense; run_option_schema_test checks
// that each name parses back to its index through the library's own parser).
const char* const kMethods[] = {"lsq", "eq4", nullptr};
const char* const kLossPolicies[] = {"retry", "stop", nullptr};
const char* const kVmcNames[] = {"vrm0", "vrm1", "arkit", nullptr};

constexpr double kNoRange = 0;
constexpr double kBig = 1e9;

#define MYOFACE_OPT(cli, key, kind, lo, hi, help, member)                                    \
  {                                                                                          \
    cli, key, OptionKind::kind, lo, hi, nullptr, help, nullptr, &Field<&RunOptions::member>, \
        nullptr, nullptr                                                                     \
  }
#define MYOFACE_INPUT(cli, key, help, member)                                  \
  {                                                                            \
    cli, key, OptionKind::kString, kNoRange, kNoRange, nullptr, help, "input", \
        &Field<&RunOptions::member>, nullptr, nullptr                          \
  }
#define MYOFACE_CHOICE(cli, key, names, help, member)                                 \
  {                                                                                   \
    cli, key, OptionKind::kChoice, kNoRange, kNoRange, names, help, nullptr, nullptr, \
        &GetChoice<&RunOptions::member>, &SetChoice<&RunOptions::member>              \
  }

const OptionSpec kSchema[] = {
    // input (one of camera / file / landmarks)
    MYOFACE_INPUT("--camera", "input.camera", "Camera index or libcamera id (default: camera 0)",
                  camera),
    MYOFACE_INPUT("--input", "input.file", "Image file, directory, glob, or .y4m video", input),
    MYOFACE_INPUT("--landmarks", "input.landmarks",
                  "Landmark file (.csv sequence or .pts), no detection", landmarks),
    MYOFACE_OPT("--width", "input.width", kInt, 16, 8192, "Camera width", camera_width),
    MYOFACE_OPT("--height", "input.height", kInt, 16, 8192, "Camera height", camera_height),
    MYOFACE_OPT("--fps", "input.fps", kDouble, 1, 240,
                "Camera frame rate (also the rate of landmark files)", camera_fps),
    MYOFACE_OPT("--max-width", "input.max_width", kInt, 16, 8192,
                "Largest frame width accepted (buffers are sized for it)", max_width),
    MYOFACE_OPT("--max-height", "input.max_height", kInt, 16, 8192,
                "Largest frame height accepted (buffers are sized for it)", max_height),
    MYOFACE_OPT(
        "--realtime", "input.realtime", kFlag, kNoRange, kNoRange,
        "Pace a file input at its frame times (Y4M rate; --fps for images), as a camera would",
        realtime),
    MYOFACE_OPT("--rig", "rig.file", kString, kNoRange, kNoRange,
                "Rig file: rig JSON (compiled in memory) or compiled .myo. Default: the built-in "
                "rig (models/default/rig.json)",
                rig),
    // calibration
    MYOFACE_OPT("--calibrate-neutral", "calibration.neutral_frames", kInt, 0,
                kMaxCalibrateNeutralFrames,
                "Take the first N frames with a face as the person's neutral", calibrate_neutral),
    MYOFACE_OPT("--calibration", "calibration.file", kString, kNoRange, kNoRange,
                "Load a saved calibration (myoface calibrate)", calibration),
    // outputs
    MYOFACE_OPT("--send-landmarks", "stream.landmarks", kFlag, kNoRange, kNoRange,
                "Add /myoface/landmarks to the myoface stream", send_landmarks),
    MYOFACE_OPT("--normalised-contractions", "stream.normalised_contractions", kFlag, kNoRange,
                kNoRange,
                "myoface stream: each muscle as c / far bound of its range (1 = the far bound, "
                "the glTF morph weight) instead of the rig's units",
                normalised_contractions),
    MYOFACE_CHOICE("--vmc-names", "stream.vmc_names", kVmcNames,
                   "VMC blend-shape names: vrm0 (VRM 0.x presets) | vrm1 (VRM 1.0) | arkit "
                   "(ARKit-52, Perfect Sync)",
                   vmc_names),
    MYOFACE_OPT("--vmc-root-position", "stream.vmc_root_position", kFlag, kNoRange, kNoRange,
                "VMC: also send the face's image offset as /VMC/Ext/Root/Pos (moves the avatar)",
                vmc_root_position),
    MYOFACE_OPT("--record", "record.csv", kString, kNoRange, kNoRange,
                "Write one CSV row per frame", record_csv),
    MYOFACE_OPT("--record-landmarks", "record.landmarks", kString, kNoRange, kNoRange,
                "Write the landmarks as CSV", record_landmarks),
    MYOFACE_OPT("--fap", "record.fap", kString, kNoRange, kNoRange, "Write an MPEG-4 FAP file",
                fap),
    MYOFACE_OPT("--http", "http.listen", kString, kNoRange, kNoRange,
                "Serve the live page on HOST:PORT (e.g. 127.0.0.1:8080; docs/live-page.md)",
                http_listen),
    MYOFACE_OPT("--http-allow-remote", "http.allow_remote", kFlag, kNoRange, kNoRange,
                "Let --http listen on an address other than loopback", http_allow_remote),
    MYOFACE_OPT("--http-token", "http.token", kString, kNoRange, kNoRange,
                "The page's access token (8..64 of [A-Za-z0-9_-]); empty: random, printed",
                http_token),
    MYOFACE_OPT("--http-fps", "http.fps", kDouble, 0.5, 60, "Live page frames per second at most",
                http_fps),
    MYOFACE_OPT("--http-clients", "http.max_clients", kInt, 1, 16, "Live page clients at once",
                http_max_clients),
    MYOFACE_OPT("--http-calibrate-frames", "http.calibrate_frames", kInt, 1, 10000,
                "Frames the page's \"Calibrate neutral now\" takes as the neutral",
                http_calibrate_frames),
    MYOFACE_OPT("--preview", "preview.dir", kString, kNoRange, kNoRange,
                "Write preview PNGs into this directory", preview_dir),
    MYOFACE_OPT("--preview-every", "preview.every", kInt, 1, 1000000, "Preview every N frames",
                preview_every),
    // solver
    MYOFACE_OPT("--smoothing", "solver.smoothing", kOnOff, kNoRange, kNoRange,
                "One Euro smoothing on|off", smoothing),
    MYOFACE_OPT("--min-cutoff", "solver.min_cutoff", kFloat, 1e-3, 1000,
                "One Euro minimum cut-off, Hz", min_cutoff),
    MYOFACE_OPT("--beta", "solver.beta", kFloat, 0, 1000, "One Euro speed coefficient", beta),
    MYOFACE_OPT("--hold", "solver.hold_seconds", kFloat, 0, 3600,
                "Hold the last face this long, then relax, s", hold_seconds),
    MYOFACE_CHOICE("--method", "solver.method", kMethods,
                   "Solver: lsq (bounded least squares) | eq4 (the paper's)", method),
    // detector
    MYOFACE_OPT("--landmark-model,--dlib-model", "detector.model", kString, kNoRange, kNoRange,
                "68-point landmark model: compact .myl (myoface compile-landmarks) or dlib .dat "
                "(default: the installed compact model, else Debian's dlib model)",
                dlib_model),
    MYOFACE_OPT("--redetect-every", "detector.redetect_every", kInt, 1, 100000,
                "Full face detection every N frames", redetect_every),
    // the run
    MYOFACE_OPT("--threads", "run.threads", kInt, 1, kMaxRunThreads,
                "1 = single-threaded, 2 = pipelined: capture + landmarks on a second thread",
                threads),
    MYOFACE_OPT("--detect-ahead", "run.detect_ahead", kOnOff, kNoRange, kNoRange,
                "With --threads 2 on a file: detect scheduled re-detection frames ahead on "
                "another thread, on|off",
                detect_ahead),
    MYOFACE_OPT("--rt-priority", "run.rt_priority", kInt, 0, 99,
                "With --threads 2: SCHED_FIFO priority 1..99 of the capture and emit threads "
                "(needs CAP_SYS_NICE or LimitRTPRIO=; 0 = normal scheduling)",
                rt_priority),
    MYOFACE_OPT("--max-frames", "run.max_frames", kLong, 0, kBig,
                "Stop after N frames (0 = no limit)", max_frames),
    MYOFACE_OPT("--quiet,-q", "run.quiet", kFlag, kNoRange, kNoRange, "No status line", quiet),
    MYOFACE_OPT("--status-every", "run.status_every", kDouble, 0.05, 3600,
                "Log line interval when not on a TTY, s", status_every_s),
    MYOFACE_CHOICE("--on-source-loss", "run.on_source_loss", kLossPolicies,
                   "retry | stop when the camera is lost", on_source_loss),
    MYOFACE_OPT("--retry-max", "run.retry_max", kInt, 0, 1000000, "Reopen attempts after a loss",
                retry_max),
    MYOFACE_OPT("--retry-backoff", "run.retry_backoff", kDouble, 0.01, 60,
                "First back-off, s (doubles, max 8 s)", retry_backoff_s),
};

#undef MYOFACE_OPT
#undef MYOFACE_INPUT
#undef MYOFACE_CHOICE

// The shortest spelling that reads back as the same value (of the type it is kept in),
// without an exponent where one is not needed ("30", not "3e+01").
std::string FormatNumber(double v, bool as_float = false) {
  char buf[64], first[64] = "";
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    const double back = std::strtod(buf, nullptr);
    if (as_float ? static_cast<float>(back) == static_cast<float>(v) : back == v) {
      if (std::strchr(buf, 'e') == nullptr) return buf;
      if (first[0] == '\0') std::snprintf(first, sizeof first, "%s", buf);
    }
  }
  return first[0] != '\0' ? first : buf;
}

}  // namespace

const OptionSpec* RunOptionSchema(std::size_t* count) {
  *count = sizeof kSchema / sizeof kSchema[0];
  return kSchema;
}

const OptionSpec* FindOptionSpec(const char* key) {
  for (const OptionSpec& s : kSchema)
    if (s.key != nullptr && std::strcmp(s.key, key) == 0) return &s;
  return nullptr;
}

std::string PrimaryCliName(const OptionSpec& spec) {
  if (spec.cli == nullptr) return "";
  std::string s = spec.cli;
  return s.substr(0, s.find(','));
}

void CopyOption(const OptionSpec& s, const RunOptions& from, RunOptions* to) {
  RunOptions& src = const_cast<RunOptions&>(from);  // field() only takes the address
  switch (s.kind) {
    case OptionKind::kString:
      *static_cast<std::string*>(s.field(*to)) = *static_cast<std::string*>(s.field(src));
      return;
    case OptionKind::kInt:
      *static_cast<int*>(s.field(*to)) = *static_cast<int*>(s.field(src));
      return;
    case OptionKind::kLong:
      *static_cast<long*>(s.field(*to)) = *static_cast<long*>(s.field(src));
      return;
    case OptionKind::kFloat:
      *static_cast<float*>(s.field(*to)) = *static_cast<float*>(s.field(src));
      return;
    case OptionKind::kDouble:
      *static_cast<double*>(s.field(*to)) = *static_cast<double*>(s.field(src));
      return;
    case OptionKind::kFlag:
    case OptionKind::kOnOff:
      *static_cast<bool*>(s.field(*to)) = *static_cast<bool*>(s.field(src));
      return;
    case OptionKind::kChoice:
      s.set_choice(*to, s.get_choice(from));
      return;
  }
}

std::string FormatOption(const OptionSpec& s, const RunOptions& o) {
  RunOptions& src = const_cast<RunOptions&>(o);  // field() only takes the address
  switch (s.kind) {
    case OptionKind::kString:
      return *static_cast<std::string*>(s.field(src));
    case OptionKind::kInt:
      return std::to_string(*static_cast<int*>(s.field(src)));
    case OptionKind::kLong:
      return std::to_string(*static_cast<long*>(s.field(src)));
    case OptionKind::kFloat:
      return FormatNumber(*static_cast<float*>(s.field(src)), true);
    case OptionKind::kDouble:
      return FormatNumber(*static_cast<double*>(s.field(src)));
    case OptionKind::kFlag:
      return *static_cast<bool*>(s.field(src)) ? "true" : "false";
    case OptionKind::kOnOff:
      return *static_cast<bool*>(s.field(src)) ? "on" : "off";
    case OptionKind::kChoice: {
      const int v = s.get_choice(o);
      for (int i = 0; s.choices[i] != nullptr; ++i)
        if (i == v) return s.choices[i];
      return "?";
    }
  }
  return "";
}

Status CheckOptionRange(const OptionSpec& s, const RunOptions& o) {
  RunOptions& src = const_cast<RunOptions&>(o);  // field() only takes the address
  double v = 0;
  switch (s.kind) {
    case OptionKind::kInt:
      v = *static_cast<int*>(s.field(src));
      break;
    case OptionKind::kLong:
      v = static_cast<double>(*static_cast<long*>(s.field(src)));
      break;
    case OptionKind::kFloat:
      v = *static_cast<float*>(s.field(src));
      break;
    case OptionKind::kDouble:
      v = *static_cast<double*>(s.field(src));
      break;
    case OptionKind::kChoice: {
      const int c = s.get_choice(o);
      int n = 0;
      while (s.choices[n] != nullptr) ++n;
      if (c < 0 || c >= n)
        return Status::Error(StatusCode::kInvalidArgument,
                             "%s: choice %d is not one of the %d names", s.key, c, n);
      return Status::Ok();
    }
    default:
      return Status::Ok();
  }
  if (!(v >= s.lo && v <= s.hi)) {
    const std::string cli = PrimaryCliName(s);
    return Status::Error(StatusCode::kInvalidArgument, "%s%s%s%s = %s: must be %s..%s",
                         s.key ? s.key : "", s.key && s.cli ? " (" : "", cli.c_str(),
                         s.key && s.cli ? ")" : "", FormatNumber(v).c_str(),
                         FormatNumber(s.lo).c_str(), FormatNumber(s.hi).c_str());
  }
  return Status::Ok();
}

}  // namespace myoface::run
