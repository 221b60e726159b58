// `myoface detect INPUT`: runs the dlib landmark detector (with tracking) over an image,
// an image sequence, a Y4M clip or a camera, and prints a line per frame; optionally
// writes the landmarks as CSV (for `--landmarks` replay) or as a .pts file (last frame).
#include <chrono>
#include <cstdio>
#include <string>

#include "command.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/input/landmark_pts.h"
#include "myoface/platform/sinks/landmark_csv_writer.h"
#include "output_paths.h"

namespace {

struct Options {
  std::string input;
  std::string csv;
  std::string pts;
  std::string model = myoface::platform::DefaultLandmarkModel();
  int max_width = 1920, max_height = 1080;
  int redetect_every = 30;
  int detect_max_width = 640;
  int frames = 0;
  bool quiet = false;
};

int Run(const Options& o) {
  using namespace myoface;
  using namespace myoface::platform;
  if (IsCameraSpec(o.input) && o.input.size() > 7) {
    const Status camera = CheckCameraName(o.input.substr(7));
    if (!camera.ok()) {
      std::fprintf(stderr, "myoface detect: %s\n", camera.message());
      return cli::kExitUsage;
    }
  }
  const Status paths =
      cli::CheckOutputPaths({{"input", o.input}}, {{"--csv", o.csv}, {"--pts", o.pts}});
  if (!paths.ok()) {
    std::fprintf(stderr, "myoface detect: %s\n", paths.message());
    return cli::kExitUsage;
  }
  FrameSourceOptions so;
  so.max_width = o.max_width;
  so.max_height = o.max_height;
  auto source = MakeFrameSource(o.input, so);
  Status st = source->Open();
  if (!st.ok()) {
    std::fprintf(stderr, "myoface detect: %s\n", st.message());
    return cli::kExitError;
  }
  DlibDetectorOptions dopt;
  dopt.model_path = o.model;
  dopt.redetect_every = o.redetect_every;
  dopt.detect_max_width = o.detect_max_width;
  DlibLandmarkDetector detector(dopt);
  st = detector.Init(o.max_width, o.max_height);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface detect: %s\n", st.message());
    return cli::kExitError;
  }
  // The same writer as `run --record-landmarks`: what it writes, --landmarks reads.
  sinks::LandmarkCsvWriter csv;
  // With the CSV on standard output, the per-frame lines go to standard error.
  std::FILE* lines = o.csv == "-" ? stderr : stdout;
  if (!o.csv.empty()) {
    st = csv.Open(o.csv.c_str(), 68);
    if (!st.ok()) {
      std::fprintf(stderr, "myoface detect: %s\n", st.message());
      return cli::kExitError;
    }
  }
  Landmarks lm, last_found;
  bool any = false;
  int frames = 0, skipped = 0;
  for (;;) {
    if (o.frames > 0 && frames >= o.frames) break;
    GrayView view;
    Status why;
    const FrameResult r = source->Next(&view, &why);
    if (r == FrameResult::kEnd) break;
    if (r == FrameResult::kRetry) continue;
    if (r == FrameResult::kSkipped) {
      std::fprintf(stderr, "myoface detect: skipped: %s\n", why.message());
      ++skipped;
      continue;
    }
    if (r == FrameResult::kFatal) {
      std::fprintf(stderr, "myoface detect: %s\n", why.message());
      return cli::kExitError;
    }
    const auto t0 = std::chrono::steady_clock::now();
    st = detector.Detect(view, &lm);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!st.ok()) {
      std::fprintf(stderr, "myoface detect: frame %llu: %s\n",
                   static_cast<unsigned long long>(view.frame), st.message());
      ++skipped;
      continue;
    }
    ++frames;
    if (lm.success) {
      last_found = lm;
      any = true;
    }
    if (!o.quiet) {
      if (lm.success) {
        std::fprintf(lines, "frame %llu: face %.0f,%.0f %.0fx%.0f %s score %.2f  %.2f ms\n",
                     static_cast<unsigned long long>(view.frame), lm.box.left, lm.box.top,
                     lm.box.width, lm.box.height, lm.tracked ? "tracked " : "detected",
                     lm.detection_score, ms);
      } else {
        std::fprintf(lines, "frame %llu: no face  %.2f ms\n",
                     static_cast<unsigned long long>(view.frame), ms);
      }
    }
    if (!o.csv.empty()) csv.Write(lm);  // a failed write is logged once; Close() reports it
  }
  source->Close();
  if (!o.csv.empty()) {
    st = csv.Close();
    if (!st.ok()) {
      std::fprintf(stderr, "myoface detect: %s: %s\n", o.csv.c_str(), st.message());
      return cli::kExitError;
    }
  }
  if (!o.pts.empty()) {
    if (!any) {
      std::fprintf(stderr, "myoface detect: no face found, %s not written\n", o.pts.c_str());
      return cli::kExitError;
    }
    st = WritePts(o.pts.c_str(), last_found);
    if (!st.ok()) {
      std::fprintf(stderr, "myoface detect: %s\n", st.message());
      return cli::kExitError;
    }
  }
  const DlibDetectorStats& s = detector.stats();
  std::fprintf(stderr,
               "%d frames (%d skipped): %llu detections, %llu tracked, %llu lost, %llu left the "
               "image, %llu without a face; %llu dropped by the source\n",
               frames, skipped, static_cast<unsigned long long>(s.detections),
               static_cast<unsigned long long>(s.tracked), static_cast<unsigned long long>(s.lost),
               static_cast<unsigned long long>(s.left_frame),
               static_cast<unsigned long long>(s.no_face),
               static_cast<unsigned long long>(source->dropped_frames()));
  if (frames == 0) {  // the job was not done: say so in the status too
    std::fprintf(stderr, "myoface detect: no frame of %s could be read\n", o.input.c_str());
    return cli::kExitError;
  }
  return any || o.pts.empty() ? cli::kExitOk : cli::kExitError;
}

void Setup(CLI::App& app, int* exit_code) {
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("detect",
                                 "Detect and track 68 facial landmarks (dlib) in "
                                 "images, a Y4M clip or a camera");
  cmd->add_option("input", opts->input,
                  "camera[:N|:ID], a .y4m file (- = stdin), an image, a directory or a glob")
      ->required();
  cmd->add_option(
      "--csv", opts->csv,
      "Write landmarks per frame as CSV (frame,x0,y0,...; - = stdout, the frame lines then "
      "go to stderr)");
  cmd->add_option("--pts", opts->pts, "Write the last frame's landmarks as an iBUG .pts file");
  cmd->add_option("--model,--landmark-model", opts->model,
                  "68-point landmark model: compact .myl or dlib .dat")
      ->capture_default_str();
  // The ranges of the run config's input.max_width/max_height: buffers are sized from these
  // before the first frame, so a huge value must be refused, not allocated.
  cmd->add_option("--max-width", opts->max_width, "Largest frame width accepted")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  cmd->add_option("--max-height", opts->max_height, "Largest frame height accepted")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  cmd->add_option("--redetect-every", opts->redetect_every,
                  "Full detection at least every N frames (0 = only when tracking is lost)")
      ->capture_default_str();
  cmd->add_option("--detect-max-width", opts->detect_max_width,
                  "Downscale frames wider than this for detection (0 = never)")
      ->capture_default_str();
  cmd->add_option("--frames", opts->frames, "Stop after N frames (0 = all)");
  cmd->add_flag("-q,--quiet", opts->quiet, "No line per frame");
  cmd->callback([opts, exit_code] { *exit_code = Run(*opts); });
}

}  // namespace

MYOFACE_COMMAND("detect", Setup);
