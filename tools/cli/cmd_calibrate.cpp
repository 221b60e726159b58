// `myoface calibrate`: the seed paper's per-person procedure (§3.4). The person shows a
// neutral face, then each of the six basic expressions; myoface records N frames of each,
// takes the robust mean of the neutral frames as the person's own neutral (so identity
// shape does not read as expression), fits per-muscle gains so the solved contractions
// of each posed expression match the rig's expression vector, and saves both to a small
// text file for `myoface run --calibration FILE`.
//
// Live camera: a countdown before each expression. Files (images, Y4M, landmark CSV):
// the frames are taken in order — N neutral, then N of each expression in the order
// printed. Exit codes as `myoface run`.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "command.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/input/landmark_csv.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/runtime/whole_file.h"
#include "myoface/solver/contraction_solver.h"
#include "output_paths.h"
#include "rig_loading.h"

namespace {

using myoface::FrameResult;
using myoface::Landmarks;
using myoface::Status;

struct CalibrateArgs {
  std::string input;
  std::string landmarks;
  std::string rig;
  std::string output = "calibration.txt";
  std::string dlib_model = myoface::platform::DefaultLandmarkModel();
  int frames = 30;
  double countdown_s = 3.0;
  bool neutral_only = false;
};

const char* const kExpressions[] = {"happiness", "anger", "surprise", "sadness", "fear", "disgust"};

/// Frames with a face, from a landmark CSV or from images through dlib.
class FaceFeed {
 public:
  Status Open(const CalibrateArgs& a) {
    if (!a.landmarks.empty()) {
      csv_ = std::make_unique<myoface::platform::LandmarkCsvSource>(a.landmarks);
      return csv_->Open();
    }
    myoface::platform::FrameSourceOptions fo;
    live_ = myoface::platform::IsCameraSpec(a.input);
    source_ = myoface::platform::MakeFrameSource(a.input, fo);
    if (!source_)
      return Status::Error(myoface::StatusCode::kUnavailable, "%s: no such source in this build",
                           a.input.c_str());
    MYOFACE_RETURN_IF_ERROR(source_->Open());
    myoface::platform::DlibDetectorOptions d;
    d.model_path = a.dlib_model;
    detector_ = std::make_unique<myoface::platform::DlibLandmarkDetector>(d);
    return detector_->Init(fo.max_width, fo.max_height);
  }
  bool live() const { return live_; }
  /// Next frame with a face; false at the end of the input.
  bool Next(Landmarks* out) {
    for (;;) {
      Status why;
      if (csv_) {
        FrameResult r = csv_->Next(out, &why);
        if (r == FrameResult::kEnd || r == FrameResult::kFatal) return false;
        if (r == FrameResult::kFrame && out->success) return true;
        continue;
      }
      myoface::GrayView view;
      FrameResult r = source_->Next(&view, &why);
      if (r == FrameResult::kEnd || r == FrameResult::kFatal) {
        if (r == FrameResult::kFatal) std::fprintf(stderr, "calibrate: %s\n", why.message());
        return false;
      }
      if (r != FrameResult::kFrame) continue;
      if (detector_->Detect(view, out).ok() && out->success) return true;
    }
  }

 private:
  std::unique_ptr<myoface::platform::LandmarkCsvSource> csv_;
  std::unique_ptr<myoface::FrameSource> source_;
  std::unique_ptr<myoface::platform::DlibLandmarkDetector> detector_;
  bool live_ = false;
};

int Execute(const CalibrateArgs& a) {
  using namespace myoface::cli;
  if (a.input.empty() == a.landmarks.empty()) {
    std::fprintf(stderr, "myoface calibrate: give exactly one of --input SPEC, --landmarks FILE\n");
    return kExitUsage;
  }
  Status st = CheckOutputPaths(
      {{"--input", a.input}, {"--landmarks", a.landmarks}, {"--rig", a.rig}}, {{"-o", a.output}});
  if (!st.ok()) {
    std::fprintf(stderr, "myoface calibrate: %s\n", st.message());
    return kExitUsage;
  }
  myoface::rigc::LoadedRig rig;
  st = LoadCommandRig(a.rig, &rig);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface calibrate: %s\n", st.message());
    return kExitUsage;
  }
  std::vector<uint8_t> arena_bytes(myoface::RigSolverBinding::ArenaBytes(*rig.rig()));
  myoface::Arena arena(arena_bytes.data(), arena_bytes.size());
  myoface::RigSolverBinding binding;
  myoface::ContractionSolver solver;
  myoface::SolverConfig config;
  config.smoothing.enabled = false;  // each frame on its own: calibration fits, not tracks
  if (!(st = binding.Init(*rig.rig(), &arena)).ok() ||
      !(st = solver.Init(binding.model(), config)).ok()) {
    std::fprintf(stderr, "myoface calibrate: %s\n", st.message());
    return kExitError;
  }
  std::vector<int> expression_index;
  if (!a.neutral_only) {
    for (const char* name : kExpressions) {
      int e = rig.rig()->FindExpression(name);
      if (e < 0) {
        std::fprintf(stderr, "myoface calibrate: rig '%s' has no expression '%s'\n",
                     rig.rig()->name(), name);
        return kExitUsage;
      }
      expression_index.push_back(e);
    }
  }
  FaceFeed feed;
  if (!(st = feed.Open(a)).ok()) {
    std::fprintf(stderr, "myoface calibrate: %s\n", st.message());
    return kExitError;
  }
  auto capture = [&](const char* what, std::vector<Landmarks>* out) {
    if (feed.live()) {
      std::printf("Make a %s face", what);
      for (int s = static_cast<int>(a.countdown_s); s > 0; --s) {
        std::printf(" ... %d", s);
        std::fflush(stdout);
        std::this_thread::sleep_for(std::chrono::seconds(1));
      }
      std::printf(" ... hold it\n");
    } else {
      std::printf("%s: taking the next %d frames with a face\n", what, a.frames);
    }
    Landmarks lm;
    while (static_cast<int>(out->size()) < a.frames && feed.Next(&lm)) out->push_back(lm);
    if (static_cast<int>(out->size()) < a.frames) {
      std::fprintf(stderr, "myoface calibrate: the input ended after %zu of %d %s frames\n",
                   out->size(), a.frames, what);
      return false;
    }
    return true;
  };
  std::vector<Landmarks> neutral;
  if (!capture("NEUTRAL", &neutral)) return kExitError;
  myoface::PersonCalibration cal;
  st = solver.CalibrateNeutral(neutral.data(), static_cast<int>(neutral.size()), &cal);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface calibrate: neutral: %s\n", st.message());
    return kExitError;
  }
  if (!a.neutral_only) {
    if (!(st = solver.SetCalibration(cal)).ok()) {
      std::fprintf(stderr, "myoface calibrate: %s\n", st.message());
      return kExitError;
    }
    std::vector<Landmarks> posed;
    std::vector<int> which;
    for (std::size_t i = 0; i < expression_index.size(); ++i) {
      std::vector<Landmarks> frames;
      std::string upper = kExpressions[i];
      for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      if (!capture(upper.c_str(), &frames)) return kExitError;
      for (const Landmarks& lm : frames) {
        posed.push_back(lm);
        which.push_back(expression_index[i]);
      }
    }
    st = solver.CalibrateGains(posed.data(), which.data(), static_cast<int>(posed.size()), &cal);
    if (!st.ok()) {
      std::fprintf(stderr, "myoface calibrate: gains: %s\n", st.message());
      return kExitError;
    }
  }
  std::vector<char> text(myoface::kMaxCalibrationTextBytes);
  std::size_t length = 0;
  st = myoface::SerializeCalibration(cal, text.data(), text.size(), &length);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface calibrate: %s\n", st.message());
    return kExitError;
  }
  // Whole or not at all (the error path closed the FILE a second time when fclose failed
  // on a full disk: a double free).
  st = myoface::WriteWholeFile(a.output, text.data(), length);
  if (!st.ok()) {
    std::fprintf(stderr, "myoface calibrate: %s\n", st.message());
    return kExitError;
  }
  std::printf("calibration of %d neutral frames%s written to %s\n", cal.neutral_frames,
              cal.has_gains ? " and per-muscle gains from 6 expressions" : "", a.output.c_str());
  if (cal.has_gains) {
    std::printf("gains:");
    for (int m = 0; m < cal.num_muscles; ++m)
      std::printf(" %s=%.2f", rig.rig()->muscle(m).name, cal.gain[m]);
    std::printf("\n");
  }
  return kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Record the person's neutral face and the six expressions; save a calibration file");
  cmd->add_option("--input", a->input, "camera | camera:N | images | clip.y4m (as myoface run)");
  cmd->add_option("--landmarks", a->landmarks,
                  "Landmark CSV: N neutral rows, then N per expression");
  myoface::cli::AddRigOption(cmd, &a->rig);
  cmd->add_option("-o,--output", a->output, "Calibration file to write")->capture_default_str();
  cmd->add_option("--frames", a->frames, "Frames per expression")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--countdown", a->countdown_s, "Seconds to get ready (camera)")
      ->capture_default_str();
  cmd->add_flag("--neutral-only", a->neutral_only, "Only the neutral face (no gains)");
  cmd->add_option("--landmark-model,--dlib-model", a->dlib_model,
                  "68-point landmark model: compact .myl or dlib .dat")
      ->capture_default_str();
  cmd->callback([a, exit_code] { *exit_code = Execute(*a); });
}

}  // namespace

MYOFACE_COMMAND("calibrate", Setup);
