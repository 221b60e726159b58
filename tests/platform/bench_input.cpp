// bench_input: per-frame cost of the platform input path.
//   detect      full HOG detection + landmarks (dlib), 512x512 photo and 640x480 frame
//   track       tracking frame: shape predictor only (myoface's allocation-free cascade)
//   dlib_own    the same prediction through dlib's own shape_predictor, for comparison
//   compact     the same tracking frame with the compact model (.myl, int8 leaves); its
//               predictor alone with and without SIMD; model load, .dat against .myl
//   y4m         a 640x480 Y4M frame read from disk; and read + tracking
//   png         stb_image decode of the 512x512 RGB photo
// The 640x480 clip is made from the astronaut photo with ffmpeg at start-up.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/image_source.h"
#include "myoface/platform/input/shape_model.h"
#include "myoface/platform/input/y4m_source.h"

#include <cstdio>
#include <cstdlib>

namespace {
// A benchmark whose detector failed measures nothing: stop with the reason.
void Must(const myoface::Status& st) {
  if (!st.ok()) {
    std::fprintf(stderr, "benchmark failed: %s\n", st.message());
    std::abort();
  }
}
}  // namespace

namespace {

using namespace myoface;
using namespace myoface::platform;

const char* kPhoto = "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";

std::string Clip640() {
  static std::string path;
  if (!path.empty()) return path;
  const std::string p = "/tmp/myoface_bench_input_640x480.y4m";
  const std::string cmd =
      std::string(MYOFACE_FFMPEG) + " -nostdin -loglevel error -y -loop 1 -i " + kPhoto +
      " -vf \"scale=384:384,pad=700:480:158:48:black,crop=640:480:'30+n':0\" -frames:v 30 "
      "-pix_fmt gray " +
      p;
  if (std::string(MYOFACE_FFMPEG).empty() || std::system(cmd.c_str()) != 0) return "";
  path = p;
  return path;
}

struct Photo {
  ImageSource source{kPhoto};
  GrayView view;
  bool ok = false;
  Photo() {
    Status why;
    ok = source.Open().ok() && source.Next(&view, &why) == FrameResult::kFrame;
  }
};

Photo& ThePhoto() {
  static Photo p;
  return p;
}

DlibLandmarkDetector* Detector(bool dlib_own, bool compact = false) {
  static std::unique_ptr<DlibLandmarkDetector> ours, theirs, small;
  auto& d = compact ? small : dlib_own ? theirs : ours;
  if (!d) {
    DlibDetectorOptions options;
    options.model_path = compact ? MYOFACE_COMPACT_MODEL : MYOFACE_DLIB_MODEL;
    options.redetect_every = 0;
    options.use_dlib_shape_predictor = dlib_own;
    d = std::make_unique<DlibLandmarkDetector>(options);
    if (!d->Init(640, 640).ok()) d.reset();
  }
  return d.get();
}

void BM_DetectPhoto512(benchmark::State& state) {
  auto* det = Detector(false);
  if (!det || !ThePhoto().ok) return state.SkipWithError("no dlib model or photo");
  Landmarks lm;
  for (auto _ : state) {
    det->Reset();
    Must(det->Detect(ThePhoto().view, &lm));
    benchmark::DoNotOptimize(lm.x_px[0]);
  }
  if (!lm.success) state.SkipWithError("no face");
}
BENCHMARK(BM_DetectPhoto512)->Unit(benchmark::kMillisecond);

void BM_Detect640x480(benchmark::State& state) {
  auto* det = Detector(false);
  const std::string clip = Clip640();
  if (!det || clip.empty()) return state.SkipWithError("no dlib model or ffmpeg");
  Y4mSource src(clip);
  GrayView v;
  Status why;
  if (!src.Open().ok() || src.Next(&v, &why) != FrameResult::kFrame)
    return state.SkipWithError("clip");
  Landmarks lm;
  for (auto _ : state) {
    det->Reset();
    Must(det->Detect(v, &lm));
    benchmark::DoNotOptimize(lm.x_px[0]);
  }
  if (!lm.success) state.SkipWithError("no face");
}
BENCHMARK(BM_Detect640x480)->Unit(benchmark::kMillisecond);

void TrackOn(benchmark::State& state, bool dlib_own, bool compact = false) {
  auto* det = Detector(dlib_own, compact);
  if (!det || !ThePhoto().ok) return state.SkipWithError("no dlib model or photo");
  Landmarks lm;
  det->Reset();
  Must(det->Detect(ThePhoto().view, &lm));
  for (auto _ : state) {
    Must(det->Detect(ThePhoto().view, &lm));
    benchmark::DoNotOptimize(lm.x_px[0]);
  }
  if (!lm.tracked) state.SkipWithError("did not track");
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_Track(benchmark::State& state) { TrackOn(state, false); }
void BM_TrackDlibOwnPredictor(benchmark::State& state) { TrackOn(state, true); }
BENCHMARK(BM_Track)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrackDlibOwnPredictor)->Unit(benchmark::kMicrosecond);
void BM_TrackCompact(benchmark::State& state) { TrackOn(state, false, true); }
BENCHMARK(BM_TrackCompact)->Unit(benchmark::kMicrosecond);

// The compact predictor alone in the photo's face box: SIMD leaf sums against the plain loop.
void PredictCompact(benchmark::State& state, bool simd) {
  size_t bytes = 0;
  if (!ThePhoto().ok || !ShapeModelFileArenaBytes(MYOFACE_COMPACT_MODEL, &bytes).ok())
    return state.SkipWithError("no compact model or photo");
  std::unique_ptr<unsigned char[]> buffer(new unsigned char[bytes]);
  Arena arena(buffer.get(), bytes);
  const ShapeModel* model = nullptr;
  ShapePredictor p;
  if (!LoadShapeModelFile(MYOFACE_COMPACT_MODEL, &arena, &model).ok() ||
      !p.Init(model, &arena).ok())
    return state.SkipWithError("compact model does not load");
  p.set_simd(simd);
  float x[68], y[68];
  for (auto _ : state) {
    p.Predict(ThePhoto().view, 170, 75, 290, 195, x, y);
    benchmark::DoNotOptimize(x[0]);
  }
}
void BM_PredictCompactSimd(benchmark::State& state) { PredictCompact(state, true); }
void BM_PredictCompactPlain(benchmark::State& state) { PredictCompact(state, false); }
BENCHMARK(BM_PredictCompactSimd)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PredictCompactPlain)->Unit(benchmark::kMicrosecond);

// Model load: the detector's Init() (HOG set-up + the landmark model), .dat against .myl.
void LoadModel(benchmark::State& state, const char* path) {
  for (auto _ : state) {
    DlibDetectorOptions options;
    options.model_path = path;
    DlibLandmarkDetector d(options);
    if (!d.Init(640, 640).ok()) return state.SkipWithError("model does not load");
  }
}
void BM_InitWithDlibModel(benchmark::State& state) { LoadModel(state, MYOFACE_DLIB_MODEL); }
void BM_InitWithCompactModel(benchmark::State& state) { LoadModel(state, MYOFACE_COMPACT_MODEL); }
BENCHMARK(BM_InitWithDlibModel)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_InitWithCompactModel)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_Y4mNext640x480(benchmark::State& state) {
  const std::string clip = Clip640();
  if (clip.empty()) return state.SkipWithError("no ffmpeg");
  Y4mSourceOptions options;
  options.loop = true;
  Y4mSource src(clip, options);
  if (!src.Open().ok()) return state.SkipWithError("clip");
  GrayView v;
  Status why;
  for (auto _ : state) {
    src.Next(&v, &why);
    benchmark::DoNotOptimize(v.data);
  }
}
BENCHMARK(BM_Y4mNext640x480)->Unit(benchmark::kMicrosecond);

void BM_Y4mPlusTrack640x480(benchmark::State& state) {
  auto* det = Detector(false);
  const std::string clip = Clip640();
  if (!det || clip.empty()) return state.SkipWithError("no dlib model or ffmpeg");
  Y4mSourceOptions options;
  options.loop = true;
  Y4mSource src(clip, options);
  if (!src.Open().ok()) return state.SkipWithError("clip");
  GrayView v;
  Status why;
  Landmarks lm;
  det->Reset();
  uint64_t tracked = 0, frames = 0;
  for (auto _ : state) {
    src.Next(&v, &why);
    Must(det->Detect(v, &lm));
    tracked += lm.tracked ? 1 : 0;
    ++frames;
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["tracked_share"] =
      frames ? static_cast<double>(tracked) / static_cast<double>(frames) : 0;
}
BENCHMARK(BM_Y4mPlusTrack640x480)->Unit(benchmark::kMicrosecond);

void BM_DecodePng512(benchmark::State& state) {
  ImageSourceOptions options;
  options.loop = true;
  ImageSource src(kPhoto, options);
  if (!src.Open().ok()) return state.SkipWithError("no photo");
  GrayView v;
  Status why;
  for (auto _ : state) {
    src.Next(&v, &why);
    benchmark::DoNotOptimize(v.data);
  }
}
BENCHMARK(BM_DecodePng512)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
