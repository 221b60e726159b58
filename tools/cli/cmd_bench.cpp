// `myoface bench`: the whole chain (frame source -> landmarks -> solver -> deformation) on a
// clip it makes from a face photo (or --input / --camera), once per landmark model and per
// thread count, and what a user compares between boards: per-stage median / p99 ms, fps
// single- and multi-threaded, heap allocations per frame, peak RSS and model load time.
// A table, or --json. docs/raspberry-pi.md says what good looks like.
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "myoface/pipeline/stage_times.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/image_source.h"
#include "new_counter.h"
#include "rig_loading.h"
#include "run_loop.h"
#include "run_options.h"

namespace {

using namespace myoface;

// A clip made in memory from one photo: the face moves 1 px per frame left and right
// across a 640x480 frame (a tracked face, re-detected every 30 frames as `run` does).
class PhotoClip final : public FrameSource {
 public:
  PhotoClip(std::string photo, int frames) : photo_(std::move(photo)), frames_(frames) {}
  Status Open() override {
    platform::ImageSource src(photo_);
    MYOFACE_RETURN_IF_ERROR(src.Open());
    GrayView v;
    Status why;
    if (src.Next(&v, &why) != FrameResult::kFrame) return why;
    w_ = v.width;
    h_ = v.height;
    img_.resize(static_cast<size_t>(w_) * h_);
    for (int r = 0; r < h_; ++r)
      std::memcpy(&img_[static_cast<size_t>(r) * w_],
                  v.data + static_cast<ptrdiff_t>(r) * v.stride_bytes, static_cast<size_t>(w_));
    frame_.assign(static_cast<size_t>(kW) * kH, 0);
    next_ = 0;
    return Status::Ok();
  }
  FrameResult Next(GrayView* view, Status*) override {
    if (next_ >= frames_) return FrameResult::kEnd;
    const int phase = next_ % 60, dx = (phase < 30 ? phase : 60 - phase) - 15;
    const int ox = (kW - w_) / 2 + dx, oy = (kH - h_) / 2;
    for (int r = 0; r < kH; ++r) {
      uint8_t* row = &frame_[static_cast<size_t>(r) * kW];
      std::memset(row, 0, kW);
      const int sr = r - oy;
      if (sr < 0 || sr >= h_) continue;
      for (int c = 0; c < kW; ++c) {
        const int sc = c - ox;
        if (sc >= 0 && sc < w_) row[c] = img_[static_cast<size_t>(sr) * w_ + sc];
      }
    }
    view->data = frame_.data();
    view->width = kW;
    view->height = kH;
    view->stride_bytes = kW;
    view->frame = static_cast<uint64_t>(next_);
    view->time_s = next_ / 30.0;
    ++next_;
    return FrameResult::kFrame;
  }
  void Close() override {}
  const char* Describe() const override { return "bench clip"; }

 private:
  static constexpr int kW = 640, kH = 480;
  std::string photo_;
  int frames_;
  int w_ = 0, h_ = 0, next_ = 0;
  std::vector<uint8_t> img_, frame_;
};

struct Options {
  std::string input, camera, photo;
  std::vector<std::string> models;
  int frames = 300;
  int threads = 2;
  bool json = false;
};

double PeakRssMb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB on Linux
}

struct Result {
  std::string model;
  int threads = 1;
  double load_s = 0, init_s = 0, fps = 0, allocs_per_frame = 0, rss_mb = 0;
  uint64_t frames = 0, tracked = 0;
  double median_ms[run::kNumStages] = {}, p99_ms[run::kNumStages] = {};
};

Status RunOnce(const Options& o, const std::string& model, int threads, const Rig& rig, Result* r) {
  r->model = model;
  r->threads = threads;
  {
    // The landmark model's load, alone: the detector's Init() (model + HOG set-up).
    platform::DlibDetectorOptions d;
    d.model_path = model;
    platform::DlibLandmarkDetector det(d);
    const double t0 = run::NowSeconds();
    MYOFACE_RETURN_IF_ERROR(det.Init(640, 480));
    r->init_s = run::NowSeconds() - t0;
    r->load_s = det.model_load_seconds();
  }
  run::RunOptions ro;
  ro.dlib_model = model;
  ro.threads = threads;
  ro.quiet = true;
  ro.max_frames = o.frames;
  std::unique_ptr<FrameSource> source;
  if (!o.input.empty()) {
    ro.input = o.input;
  } else if (!o.camera.empty()) {
    ro.camera = o.camera;
    ro.camera_given = true;
  } else {
    source = std::make_unique<PhotoClip>(o.photo, o.frames);
  }
  run::RunLoop loop;
  MYOFACE_RETURN_IF_ERROR(loop.Init(ro, rig, std::move(source)));
  const uint64_t news0 = cli::NewCallsSoFar();
  const double t0 = run::NowSeconds();
  volatile std::sig_atomic_t stop = 0;
  const run::RunEnd end = loop.Run(&stop);
  const double wall = run::NowSeconds() - t0;
  if (end == run::RunEnd::kError || end == run::RunEnd::kSourceLost) return loop.end_status();
  r->frames = loop.counters().frames;
  r->tracked = loop.counters().tracked;
  r->fps = wall > 0 ? static_cast<double>(r->frames) / wall : 0;
  r->allocs_per_frame =
      r->frames ? static_cast<double>(cli::NewCallsSoFar() - news0) / static_cast<double>(r->frames)
                : 0;
  for (int s = 0; s < run::kNumStages; ++s) {
    r->median_ms[s] = 1e3 * loop.times().Quantile(s, 0.5);
    r->p99_ms[s] = 1e3 * loop.times().Quantile(s, 0.99);
  }
  r->rss_mb = PeakRssMb();
  return Status::Ok();
}

int Run(Options o) {
  if (o.models.empty()) o.models.push_back(platform::DefaultLandmarkModel());
  if (o.input.empty() && o.camera.empty() && o.photo.empty()) {
    std::fprintf(stderr,
                 "myoface bench: no face photo for the clip (give --photo, --input or --camera)\n");
    return cli::kExitUsage;
  }
  rigc::LoadedRig rig;
  Status st = cli::LoadCommandRig("", &rig);
  std::vector<Result> results;
  // Each model at 1 and at `threads` threads, the models in the order given: peak RSS is
  // the process's so far, so give the smaller model first.
  for (const std::string& m : o.models) {
    for (int t : {1, o.threads}) {
      if (!st.ok()) break;
      if (t == 1 && !results.empty() && results.back().model == m && results.back().threads == 1)
        continue;
      Result r;
      st = RunOnce(o, m, t, *rig.rig(), &r);
      if (st.ok()) results.push_back(r);
      if (o.threads == 1) break;
    }
  }
  if (!st.ok()) {
    std::fprintf(stderr, "myoface bench: %s\n", st.message());
    return cli::kExitError;
  }
  if (o.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const Result& r : results) {
      nlohmann::json j;
      j["landmark_model"] = r.model;
      j["threads"] = r.threads;
      j["frames"] = r.frames;
      j["tracked"] = r.tracked;
      j["fps"] = r.fps;
      j["allocations_per_frame"] = r.allocs_per_frame;
      j["peak_rss_mb"] = r.rss_mb;
      j["model_load_s"] = r.load_s;
      j["detector_init_s"] = r.init_s;
      for (int s = 0; s < run::kNumStages; ++s) {
        j["stages_ms"][run::StageName(s)] = {{"median", r.median_ms[s]}, {"p99", r.p99_ms[s]}};
      }
      out.push_back(j);
    }
    std::printf("%s\n", out.dump(2).c_str());
    return cli::kExitOk;
  }
  for (const Result& r : results) {
    std::printf(
        "%s, %d thread%s: %llu frames (%llu tracked), %.1f fps, %.1f allocations/frame "
        "(re-detections included), peak RSS %.1f MB, model load %.3f s (detector init %.3f s)\n",
        r.model.c_str(), r.threads, r.threads == 1 ? "" : "s",
        static_cast<unsigned long long>(r.frames), static_cast<unsigned long long>(r.tracked),
        r.fps, r.allocs_per_frame, r.rss_mb, r.load_s, r.init_s);
    std::printf("  %-10s %10s %10s\n", "stage", "median ms", "p99 ms");
    for (int s = 0; s < run::kNumStages; ++s)
      std::printf("  %-10s %10.3f %10.3f\n", run::StageName(s), r.median_ms[s], r.p99_ms[s]);
  }
  return cli::kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "bench",
      "Time the whole chain on this machine: per-stage median/p99, fps at 1 and N "
      "threads, allocations per frame, peak RSS, model load (see docs/raspberry-pi.md)");
  cmd->add_option("--input", o->input,
                  "Run on this file (image, directory, .y4m) instead of the made clip");
  cmd->add_option("--camera", o->camera, "Run on this camera instead of the made clip");
  cmd->add_option("--photo", o->photo, "Face photo the clip is made from")->capture_default_str();
  // The photo the package installs, else the one python3-skimage ships.
  for (const char* p : {MYOFACE_BENCH_PHOTO_INSTALLED,
                        "/usr/lib/python3/dist-packages/skimage/data/astronaut.png"}) {
    if (std::FILE* f = std::fopen(p, "rb")) {
      std::fclose(f);
      o->photo = p;
      break;
    }
  }
  cmd->add_option(
      "--landmark-model", o->models,
      "Landmark model(s) to time, .myl or .dat; repeat to compare (default: the default model)");
  cmd->add_option("--frames", o->frames, "Frames per run")
      ->capture_default_str()
      ->check(CLI::Range(10, 100000));
  cmd->add_option("--threads", o->threads, "Thread count of the multi-threaded run")
      ->capture_default_str()
      ->check(CLI::Range(1, 4));
  cmd->add_flag("--json", o->json, "Print JSON instead of the table");
  cmd->callback([o, exit_code] { *exit_code = Run(*o); });
}

}  // namespace

MYOFACE_COMMAND("bench", Setup);
