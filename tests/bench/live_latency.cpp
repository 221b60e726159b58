// bench_live_latency: capture -> packet latency of the pipelined run on a camera-like
// source, side by side in one process (issue 17, section 1):
//   today       detections inside Detect() on the tracking thread (re-detection every 30)
//   background  detections on the detector's own thread, reconciled (ceiling 30)
//   no redetect background, redetect_every 0: only the first detection, then tracking
//               (detections only when the fit check asks; on this clip it does not)
//   ... rt      the same with rt_priority 10: the capture and emit threads under
//               SCHED_FIFO (needs root, CAP_SYS_NICE or RLIMIT_RTPRIO; refused, the row
//               says "refused" and runs with normal scheduling)
// The source is tests/run/test_camera.h: 640x480 frames of the astronaut photo panning,
// made on a 30 fps clock whether read or not, dropped when not read in time.
//   bench_live_latency [--frames N] [--fps F] [--rounds R] [--model PATH] [--only NAMES]
// (--only "background,bg rt": the configurations whose names are in NAMES.) Each round
// runs every configuration once, so rounds alternate them on a noisy machine.
// Prints one table row per configuration and round: median / p99 / max capture -> packet
// (ms), the landmark stage's p99, the median queue wait between the stages, the summed
// stage medians of a frame, frames dropped by the camera, detections.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/rigc/rig_file.h"
#include "myoface/runtime/default_rig.h"
#include "run_loop.h"
#include "test_camera.h"

namespace {

using namespace myoface;

struct Config {
  const char* name;
  bool background;
  int redetect_every;
  int rt_priority;
};

int RunOne(const Config& cfg, const Rig& rig, const std::vector<test::ClipFrame>& clip,
           const std::string& model, long frames, double fps) {
  auto camera = std::make_unique<test::TestCamera>(&clip, fps, static_cast<uint64_t>(frames));
  test::TestCamera* cam = camera.get();
  platform::DlibDetectorOptions d;
  d.model_path = model;
  d.background_detection = cfg.background;
  d.redetect_every = cfg.redetect_every;
  auto detector = std::make_unique<platform::DlibLandmarkDetector>(d);
  platform::DlibLandmarkDetector* det = detector.get();
  run::RunOptions o;
  o.quiet = true;
  o.threads = 2;
  o.rt_priority = cfg.rt_priority;
  o.max_width = 640;
  o.max_height = 480;
  o.udp.push_back(run::UdpTarget{"127.0.0.1", 39540, sinks::Protocol::kMyoface});
  o.udp.push_back(run::UdpTarget{"127.0.0.1", 39541, sinks::Protocol::kVmc});
  o.udp.push_back(run::UdpTarget{"127.0.0.1", 39542, sinks::Protocol::kOpenSeeFace});
  run::RunLoop loop;
  const Status st = loop.Init(o, rig, std::move(camera), std::move(detector));
  if (!st.ok()) {
    std::fprintf(stderr, "bench_live_latency: %s\n", st.message());
    return 1;
  }
  loop.set_drop_when_slow(true);  // a camera's policy
  loop.Run(nullptr);
  run::StageTimes& t = loop.times();
  const double sum = t.Quantile(run::kLandmarks, 0.5) + t.Quantile(run::kSolve, 0.5) +
                     t.Quantile(run::kDeform, 0.5) + t.Quantile(run::kSinks, 0.5);
  std::printf(
      "| %-14s | %6llu | %7.2f | %7.2f | %7.2f | %7.2f | %6.3f | %7.2f | %5.2f | %4llu | %4llu | "
      "%4llu |%s\n",
      cfg.name, static_cast<unsigned long long>(loop.counters().frames),
      t.Quantile(run::kTotal, 0.5) * 1e3, t.Quantile(run::kTotal, 0.99) * 1e3,
      t.max(run::kTotal) * 1e3, t.Quantile(run::kLandmarks, 0.99) * 1e3,
      t.Quantile(run::kQueue, 0.5) * 1e3, sum * 1e3, cam->max_age_s() * 1e3,
      static_cast<unsigned long long>(cam->dropped_frames()),
      static_cast<unsigned long long>(loop.counters().dropped),
      static_cast<unsigned long long>(det->stats().detections),
      cfg.rt_priority > 0 && loop.thread_scheduling().error != 0 ? " rt refused" : "");
  std::fflush(stdout);
  return 0;
}

}  // namespace

// A bound UDP socket on 127.0.0.1:port that nobody reads: the datagrams are accepted (and
// dropped when its buffer is full) instead of bouncing as "connection refused".
int Sink(int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

int main(int argc, char** argv) {
  long frames = 600;
  double fps = 30;
  int rounds = 1;
  std::string only;
  std::string model = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames"))
      frames = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--fps"))
      fps = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--rounds"))
      rounds = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--model"))
      model = argv[i + 1];
    else if (!std::strcmp(argv[i], "--only"))
      only = argv[i + 1];
  }
  const int sinks[] = {Sink(39540), Sink(39541), Sink(39542)};
  std::size_t size = 0;
  const uint8_t* blob = DefaultRigBlob(&size);
  rigc::LoadedRig rig;
  if (!rigc::LoadRigBlob(std::vector<uint8_t>(blob, blob + size), "default rig", &rig).ok())
    return 1;
  if (test::AstronautGray().pixels.empty()) {
    std::fprintf(stderr, "bench_live_latency: astronaut.png (python3-skimage) not found\n");
    return 1;
  }
  // 300 frames of a slow pan (0.5 px per frame), then back: a face always in view.
  std::vector<test::ClipFrame> clip;
  for (int k = 0; k < 300; ++k) clip.push_back(test::PhotoAt(40 + 0.5f * k, -16));
  for (int k = 299; k >= 0; --k) clip.push_back(test::PhotoAt(40 + 0.5f * k, -16));
  const Config configs[] = {{"today", false, 30, 0},
                            {"background", true, 30, 0},
                            {"bg rt", true, 30, 10},
                            {"no redetect", true, 0, 0},
                            {"no redetect rt", true, 0, 10}};
  std::printf(
      "camera: 640x480, %.0f fps, %ld frames per run; threads 2 (drop when slow); "
      "3 UDP protocols to 127.0.0.1\n\n",
      fps, frames);
  std::printf(
      "| detections   | frames | median  | p99     | max     | lmk p99 | queue  | stages  | age   "
      "| cam drop | ring drop | det |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int r = 0; r < rounds; ++r)
    for (const Config& c : configs) {
      if (!only.empty() &&
          ("," + only + ",").find("," + std::string(c.name) + ",") == std::string::npos)
        continue;
      if (RunOne(c, *rig.rig(), clip, model, frames, fps) != 0) return 1;
    }
  std::printf(
      "\nms: capture -> packet median / p99 / max; lmk p99 = the landmark stage's p99; queue = "
      "median wait between the stages; "
      "stages = sum of the landmark, solve, deform and sink medians; age = the camera's "
      "largest tick -> Next() delay; cam drop = frames the camera replaced unread; "
      "ring drop = frames the emit stage skipped; det = detections\n");
  for (int fd : sinks)
    if (fd >= 0) close(fd);
  return 0;
}
