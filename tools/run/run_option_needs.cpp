#include "run_option_needs.h"

namespace myoface::run {
namespace {

bool Pipelined(const RunOptions& o) { return o.threads >= 2; }
bool LivePage(const RunOptions& o) { return !o.http_listen.empty(); }
bool Preview(const RunOptions& o) { return !o.preview_dir.empty(); }
bool Smoothing(const RunOptions& o) { return o.smoothing; }
bool Retry(const RunOptions& o) { return o.on_source_loss == SourceLossPolicy::kRetry; }
bool SendsTo(const RunOptions& o, sinks::Protocol p) {
  for (const UdpTarget& t : o.udp)
    if (t.protocol == p) return true;
  return false;
}
bool MyofaceStream(const RunOptions& o) { return SendsTo(o, sinks::Protocol::kMyoface); }
bool VmcStream(const RunOptions& o) { return SendsTo(o, sinks::Protocol::kVmc); }

constexpr const char* kThreads = "--threads 2 (run.threads)";
constexpr const char* kHttp = "--http HOST:PORT (http.listen)";
constexpr const char* kMyofaceUdp = "a myoface destination (--udp HOST:PORT, [[udp]])";
constexpr const char* kVmcUdp =
    "a VMC destination (--udp HOST:PORT --protocol vmc, [[udp]] protocol = \"vmc\")";

// Not here: run.detect_ahead (on by default; "off" with one thread asks for what already
// happens), the input's camera settings (also the rate of landmark files, and the
// default input is a camera).
const OptionNeed kNeeds[] = {
    {"run.rt_priority", kThreads, Pipelined},
    {"http.allow_remote", kHttp, LivePage},
    {"http.token", kHttp, LivePage},
    {"http.fps", kHttp, LivePage},
    {"http.max_clients", kHttp, LivePage},
    {"http.calibrate_frames", kHttp, LivePage},
    {"preview.every", "--preview DIR (preview.dir)", Preview},
    {"solver.min_cutoff", "--smoothing on (solver.smoothing)", Smoothing},
    {"solver.beta", "--smoothing on (solver.smoothing)", Smoothing},
    {"run.retry_max", "--on-source-loss retry (run.on_source_loss)", Retry},
    {"run.retry_backoff", "--on-source-loss retry (run.on_source_loss)", Retry},
    {"stream.landmarks", kMyofaceUdp, MyofaceStream},
    {"stream.normalised_contractions", kMyofaceUdp, MyofaceStream},
    {"stream.vmc_names", kVmcUdp, VmcStream},
    {"stream.vmc_root_position", kVmcUdp, VmcStream},
};

}  // namespace

const OptionNeed* RunOptionNeeds(std::size_t* count) {
  *count = sizeof kNeeds / sizeof kNeeds[0];
  return kNeeds;
}

bool OptionIsSet(const OptionSpec& spec, const RunOptions& o) {
  static const RunOptions kDefaults;
  return FormatOption(spec, o) != FormatOption(spec, kDefaults);
}

}  // namespace myoface::run
