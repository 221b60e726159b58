// bench_run_clip: the run loop of `myoface run` on one input, for tools/bench.sh. It is
// the same RunLoop the CLI drives (tools/run), without the CLI layer, so the end-to-end
// report does not depend on every subcommand building.
//   bench_run_clip --input CLIP [--threads N] [--detect-ahead 0|1] [--redetect-every N]
//                  [--udp-port P]
// Streams the three protocols to 127.0.0.1:P (when given) and prints the run summary and
// the process CPU time of Run() (both threads).
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "myoface/rigc/rig_file.h"
#include "myoface/runtime/default_rig.h"
#include "run_loop.h"

namespace {
double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace myoface;
  run::RunOptions o;
  o.quiet = true;
  int port = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--input")
      o.input = v;
    else if (k == "--threads")
      o.threads = std::atoi(v);
    else if (k == "--redetect-every")
      o.redetect_every = std::atoi(v);
    else if (k == "--detect-ahead")
      o.detect_ahead = std::atoi(v) != 0;
    else if (k == "--udp-port")
      port = std::atoi(v);
    else if (k == "--max-width")
      o.max_width = std::atoi(v);
    else if (k == "--max-height")
      o.max_height = std::atoi(v);
    else {
      std::fprintf(stderr, "bench_run_clip: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (port > 0)
    for (sinks::Protocol p :
         {sinks::Protocol::kMyoface, sinks::Protocol::kVmc, sinks::Protocol::kOpenSeeFace})
      o.udp.push_back({"127.0.0.1", port, p});
  std::size_t size = 0;
  const uint8_t* blob = DefaultRigBlob(&size);
  rigc::LoadedRig rig;
  Status st = rigc::LoadRigBlob(std::vector<uint8_t>(blob, blob + size), "default rig", &rig);
  if (!st.ok()) {
    std::fprintf(stderr, "bench_run_clip: %s\n", st.message());
    return 1;
  }
  run::RunLoop loop;
  st = loop.Init(o, *rig.rig());
  if (!st.ok()) {
    std::fprintf(stderr, "bench_run_clip: %s\n", st.message());
    return 1;
  }
  // Process CPU time of the loop alone (both threads; not the model loading in Init()).
  double c0 = CpuSeconds();
  run::RunEnd end = loop.Run(nullptr);
  double cpu = CpuSeconds() - c0;
  loop.PrintSummary(stdout);
  std::printf("run cpu: %.3f s (%.1f fps cpu)\n", cpu,
              static_cast<double>(loop.counters().frames) / (cpu > 0 ? cpu : 1e-9));
  return end == run::RunEnd::kInputEnded ? 0 : 1;
}
