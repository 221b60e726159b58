// dlib detector on a real photograph (skimage's public-domain NASA astronaut portrait):
// where the primary face is, landmark order, the smile, and tracking on a clip made from
// the photo with ffmpeg at test time. Skips when the photo, the model or dlib is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "alloc_counter.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/image_source.h"
#include "myoface/platform/input/y4m_source.h"
#include "myoface/runtime/pupil_locator.h"
#include "test_files.h"

namespace myoface::platform {
namespace {

// Her face in the 512x512 photo, read off a 3x enlarged crop with a 10 px grid by eye
// (independent of dlib): the face, hairline to chin and cheek to cheek, lies within this
// rectangle; pupils at about (202, 102) and (247, 102); nose tip about (227, 128); mouth
// corners at y ~ 142; chin at y ~ 180.
constexpr float kFaceLeft = 160, kFaceTop = 60, kFaceRight = 290, kFaceBottom = 200;
constexpr float kEyesY = 102, kLeftPupilX = 202, kRightPupilX = 247, kNoseTipX = 227,
                kNoseTipY = 128, kChinY = 180;

float Mean(const Landmarks& lm, int from, int to, bool y) {
  float s = 0;
  for (int i = from; i <= to; ++i) s += y ? lm.y_px[i] : lm.x_px[i];
  return s / static_cast<float>(to - from + 1);
}

class DlibAstronaut : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!DlibSupportBuiltIn() || !test::FileExists(MYOFACE_DLIB_MODEL) ||
        !test::FileExists(test::AstronautPath())) {
      return;
    }
    DlibDetectorOptions options;
    options.model_path = MYOFACE_DLIB_MODEL;
    options.redetect_every = 0;  // only when lost: lets the tracking test count re-detections
    detector_ = new DlibLandmarkDetector(options);
    const Status st = detector_->Init(640, 640);
    if (!st.ok()) {
      std::fprintf(stderr, "dlib init failed: %s\n", st.message());
      delete detector_;
      detector_ = nullptr;
    }
    image_ = new ImageSource(test::AstronautPath());
    if (!image_->Open().ok() || image_->Next(&photo_, &why_) != FrameResult::kFrame) photo_ = {};
  }
  static void TearDownTestSuite() {
    delete detector_;
    delete image_;
    detector_ = nullptr;
    image_ = nullptr;
  }
  void SetUp() override {
    if (!DlibSupportBuiltIn()) GTEST_SKIP() << "built without dlib";
    if (!test::FileExists(MYOFACE_DLIB_MODEL))
      GTEST_SKIP() << "no dlib model at " << MYOFACE_DLIB_MODEL;
    if (!test::FileExists(test::AstronautPath()))
      GTEST_SKIP() << "astronaut.png (python3-skimage) absent";
    ASSERT_NE(detector_, nullptr);
    ASSERT_FALSE(photo_.empty());
    detector_->Reset();
  }
  static DlibLandmarkDetector* detector_;
  static ImageSource* image_;
  static GrayView photo_;
  static Status why_;
};
DlibLandmarkDetector* DlibAstronaut::detector_ = nullptr;
ImageSource* DlibAstronaut::image_ = nullptr;
GrayView DlibAstronaut::photo_;
Status DlibAstronaut::why_;

TEST_F(DlibAstronaut, PupilsFromTheImageLandInsideTheIrises) {
  // Her irises read by eye off a 12x crop with a 2 px grid (finer than the reading
  // above): centres (246, 102.5) (the subject's left eye, image right) and (203.7, 100.5),
  // radius ~3.5 px. A pupil found within that circle is inside the iris.
  constexpr float kIrisX[2] = {246.0f, 203.7f}, kIrisY[2] = {102.5f, 100.5f};
  constexpr float kIrisRadius = 3.5f;
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  ASSERT_TRUE(lm.success);
  PupilLocator locator;
  locator.Locate(photo_, &lm);
  for (int e = 0; e < 2; ++e) {
    ASSERT_TRUE(lm.pupil_found[e]) << "eye " << e;
    const float d = std::hypot(lm.pupil_x_px[e] - kIrisX[e], lm.pupil_y_px[e] - kIrisY[e]);
    std::printf("pupil %d at (%.1f, %.1f), %.1f px from the labelled centre\n", e, lm.pupil_x_px[e],
                lm.pupil_y_px[e], d);
    EXPECT_LT(d, kIrisRadius) << "eye " << e;
  }
}

TEST_F(DlibAstronaut, PrimaryFaceIsHerFaceChosenByScore) {
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  ASSERT_TRUE(lm.success);
  EXPECT_FALSE(lm.tracked);
  EXPECT_GT(lm.detection_score, 0.0f);
  const FaceBox& b = lm.box;
  std::printf("[ info ] box %.0f,%.0f %.0fx%.0f score %.3f\n", b.left, b.top, b.width, b.height,
              lm.detection_score);
  EXPECT_GE(b.left, kFaceLeft);
  EXPECT_GE(b.top, kFaceTop);
  EXPECT_LE(b.left + b.width, kFaceRight);
  EXPECT_LE(b.top + b.height, kFaceBottom);
  EXPECT_GT(b.width, 60.0f);  // a face, not a speck

  // With a permissive threshold the detector also reports weaker boxes elsewhere (lower in
  // the image, on the suit). The primary face must still be hers: the choice is by score,
  // not by size.
  detector_->set_detect_threshold(-1.0);
  FaceBox boxes[kMaxDetectedFaces];
  float scores[kMaxDetectedFaces];
  int n = 0;
  ASSERT_TRUE(detector_->DetectFaces(photo_, boxes, scores, kMaxDetectedFaces, &n).ok());
  detector_->Reset();
  Landmarks loose;
  ASSERT_TRUE(detector_->Detect(photo_, &loose).ok());
  detector_->set_detect_threshold(0.0);
  ASSERT_GE(n, 2) << "expected a weaker second detection at threshold -1";
  bool larger_elsewhere = false;
  for (int i = 0; i < n; ++i) {
    std::printf("[ info ] threshold -1: box %d at %.0f,%.0f %.0fx%.0f score %.3f\n", i,
                boxes[i].left, boxes[i].top, boxes[i].width, boxes[i].height, scores[i]);
    if (i > 0) {
      EXPECT_LE(scores[i], scores[0]);
      larger_elsewhere |= boxes[i].width > b.width && boxes[i].top > kFaceBottom - 40;
    }
  }
  EXPECT_FLOAT_EQ(loose.box.left, b.left);  // still her face
  EXPECT_FLOAT_EQ(loose.box.top, b.top);
  EXPECT_TRUE(larger_elsewhere) << "the larger false detection on the suit was not reported";
}

TEST_F(DlibAstronaut, LandmarksAreInsideTheBoxInTheRightOrderAndShowTheSmile) {
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  ASSERT_TRUE(lm.success);
  ASSERT_EQ(lm.count, 68);
  // dlib's box is tight: the jaw line reaches a little beyond it, so allow 15% of its size.
  const FaceBox& b = lm.box;
  const float mx = 0.15f * b.width, my = 0.15f * b.height;
  for (int i = 0; i < 68; ++i) {
    EXPECT_GE(lm.x_px[i], b.left - mx) << i;
    EXPECT_LE(lm.x_px[i], b.left + b.width + mx) << i;
    EXPECT_GE(lm.y_px[i], b.top - my) << i;
    EXPECT_LE(lm.y_px[i], b.top + b.height + my) << i;
    EXPECT_FLOAT_EQ(lm.confidence[i], 1.0f) << i;
  }
  // iBUG-68: brows 17-26, nose 27-35 (tip 30), eyes 36-41 (image left) and 42-47, mouth 48-67.
  const float eyes_y = Mean(lm, 36, 47, true), nose_tip_y = lm.y_px[30];
  const float mouth_y = Mean(lm, 48, 67, true), brows_y = Mean(lm, 17, 26, true);
  EXPECT_LT(brows_y, eyes_y);
  EXPECT_LT(eyes_y, nose_tip_y);
  EXPECT_LT(nose_tip_y, mouth_y);
  EXPECT_LT(mouth_y, lm.y_px[8]);  // chin lowest
  EXPECT_NEAR(eyes_y, kEyesY, 6.0f);
  EXPECT_NEAR(Mean(lm, 36, 41, false), kLeftPupilX, 6.0f);
  EXPECT_NEAR(Mean(lm, 42, 47, false), kRightPupilX, 6.0f);
  EXPECT_NEAR(lm.x_px[30], kNoseTipX, 6.0f);
  EXPECT_NEAR(nose_tip_y, kNoseTipY, 6.0f);
  EXPECT_NEAR(lm.y_px[8], kChinY, 8.0f);
  // Left/right: point 36 (outer corner of the eye on the image's left) left of 45, etc.
  EXPECT_LT(Mean(lm, 36, 41, false), lm.x_px[30]);
  EXPECT_GT(Mean(lm, 42, 47, false), lm.x_px[30]);
  EXPECT_LT(lm.x_px[0], lm.x_px[16]);
  EXPECT_LT(lm.x_px[48], lm.x_px[54]);
  EXPECT_LT(lm.x_px[17], lm.x_px[26]);
  // She smiles: both mouth corners are higher (smaller y) than the lower-lip centre.
  EXPECT_LT(lm.y_px[48], lm.y_px[57]);
  EXPECT_LT(lm.y_px[54], lm.y_px[57]);
  std::printf("[ info ] corners y %.1f %.1f, lower lip y %.1f\n", lm.y_px[48], lm.y_px[54],
              lm.y_px[57]);
}

TEST_F(DlibAstronaut, TracksAShiftingRotatingClipWithin2PxOfFreshDetections) {
  if (!test::HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not found at configure time";
  const std::string dir = test::ScratchDir("track");
  const std::string clip = dir + "/track.y4m";
  constexpr int kFrames = 16;
  // 2 px right + 1 px down per frame and a slow rotation (0.25 deg per frame).
  ASSERT_TRUE(test::Ffmpeg(std::string("-loop 1 -i ") + test::AstronautPath() +
                           " -vf \"rotate=a='0.0044*n':c=black,crop=448:448:'32+2*n':'32+n'\""
                           " -frames:v " +
                           std::to_string(kFrames) + " -pix_fmt gray " + clip));
  Y4mSource source(clip);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  int frames = 0, tracked = 0;
  const uint64_t detections_before = detector_->stats().detections;
  float worst_mean = 0, worst_point = 0, worst_corr = 1;
  while (source.Next(&view, &why) == FrameResult::kFrame) {
    Landmarks lm;
    ASSERT_TRUE(detector_->Detect(view, &lm).ok());
    ASSERT_TRUE(lm.success) << "frame " << frames;
    tracked += lm.tracked ? 1 : 0;
    if (lm.tracked) worst_corr = std::min(worst_corr, detector_->last_appearance_correlation());
    // A fresh detection on the same frame, without touching the tracking state.
    FaceBox boxes[kMaxDetectedFaces];
    float scores[kMaxDetectedFaces];
    int n = 0;
    ASSERT_TRUE(detector_->DetectFaces(view, boxes, scores, kMaxDetectedFaces, &n).ok());
    ASSERT_GE(n, 1) << "frame " << frames;
    Landmarks fresh;
    ASSERT_TRUE(detector_->PredictInBox(view, boxes[0], &fresh).ok());
    float sum = 0, max = 0;
    for (int i = 0; i < 68; ++i) {
      const float d = std::hypot(lm.x_px[i] - fresh.x_px[i], lm.y_px[i] - fresh.y_px[i]);
      sum += d;
      max = std::max(max, d);
    }
    const float mean = sum / 68;
    // Every point within 2 px of the fresh detection's (measured worst: 1.41 px).
    EXPECT_LE(max, 2.0f) << "frame " << frames << " mean " << mean;
    worst_mean = std::max(worst_mean, mean);
    worst_point = std::max(worst_point, max);
    ++frames;
  }
  EXPECT_EQ(frames, kFrames);
  // Frame 0 detects; the rest should be tracked (re-detection only if the fit check fails).
  EXPECT_GE(tracked, kFrames - 3);
  std::printf(
      "[ info ] %d frames, %d tracked, %llu detections; tracked vs fresh: worst mean %.2f px, "
      "worst point %.2f px; lowest appearance correlation %.3f\n",
      frames, tracked,
      static_cast<unsigned long long>(detector_->stats().detections - detections_before),
      worst_mean, worst_point, worst_corr);
}

// Tracking frames (shape predictor only, myoface's evaluation of the dlib model) make no
// heap allocation. A full detection does: dlib's HOG pyramid allocates inside
// scan_fhog_pyramid; that count is measured here (docs/platform.md) and must be stable from
// frame to frame.
TEST_F(DlibAstronaut, TrackingDoesNotAllocateDetectionAllocationsAreStable) {
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());  // detection + first tracking state
  uint64_t track[3], detect[2];
  for (uint64_t& c : track) {
    test::AllocCounter counter;
    ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
    ASSERT_TRUE(lm.tracked);
    c = counter.count();
  }
  for (uint64_t& c : detect) {
    detector_->Reset();
    test::AllocCounter counter;
    ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
    ASSERT_FALSE(lm.tracked);
    c = counter.count();
  }
  std::printf("[ info ] allocations per frame: tracking %llu, full detection (dlib HOG) %llu\n",
              static_cast<unsigned long long>(track[0]),
              static_cast<unsigned long long>(detect[0]));
  EXPECT_EQ(track[0], 0u);
  EXPECT_EQ(track[1], 0u);
  EXPECT_EQ(track[2], 0u);
  EXPECT_EQ(detect[0], detect[1]);
}

// myoface's allocation-free cascade must give dlib's own shape_predictor's answer (dlib
// rounds its points to integers, so within 0.5 px plus rounding of sampled pixels).
TEST_F(DlibAstronaut, CascadeMatchesDlibsOwnShapePredictor) {
  DlibDetectorOptions options;
  options.model_path = MYOFACE_DLIB_MODEL;
  options.use_dlib_shape_predictor = true;
  DlibLandmarkDetector reference(options);
  ASSERT_TRUE(reference.Init(640, 640).ok());
  Landmarks ours, theirs;
  ASSERT_TRUE(detector_->Detect(photo_, &ours).ok());
  // The same box through both predictors, plus boxes shifted off the detector's box.
  for (const float shift : {0.0f, 3.0f, -5.0f}) {
    FaceBox box = ours.box;
    box.left += shift;
    box.top -= shift;
    ASSERT_TRUE(detector_->PredictInBox(photo_, box, &ours).ok());
    ASSERT_TRUE(reference.PredictInBox(photo_, box, &theirs).ok());
    float worst = 0;
    for (int i = 0; i < 68; ++i) {
      worst = std::max(worst, std::max(std::fabs(ours.x_px[i] - theirs.x_px[i]),
                                       std::fabs(ours.y_px[i] - theirs.y_px[i])));
    }
    std::printf("[ info ] box shift %+.0f: largest difference to dlib's predictor %.3f px\n", shift,
                worst);
    EXPECT_LE(worst, 0.75f) << "shift " << shift;
  }
}

// When the face vanishes, the tracked shape fails the fit check (or the re-detection finds
// nothing): the frame reports no face instead of a hallucinated one, and the next frame
// with the face is a fresh detection.
TEST_F(DlibAstronaut, LosingTheFaceForcesADetection) {
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  ASSERT_TRUE(lm.tracked);
  std::vector<uint8_t> flat(static_cast<size_t>(photo_.stride_bytes) * photo_.height, 90);
  GrayView blank = photo_;
  blank.data = flat.data();
  const uint64_t detections = detector_->stats().detections;
  ASSERT_TRUE(detector_->Detect(blank, &lm).ok());
  EXPECT_FALSE(lm.success);
  EXPECT_EQ(detector_->stats().detections, detections + 1);
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  EXPECT_TRUE(lm.success);
  EXPECT_FALSE(lm.tracked);
}

// A jump the tracker cannot follow (the face moves 100 px between frames): the fit check
// must notice, and the re-detection must find the face at its new place.
TEST_F(DlibAstronaut, AJumpIsCaughtAndRedetected) {
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  const float left = lm.box.left;
  GrayView jumped = photo_;
  jumped.data += 100;  // the same photo seen 100 px further right: the face moves left
  jumped.width -= 100;
  const uint64_t detections = detector_->stats().detections;
  ASSERT_TRUE(detector_->Detect(jumped, &lm).ok());
  ASSERT_TRUE(lm.success);
  EXPECT_FALSE(lm.tracked);
  EXPECT_EQ(detector_->stats().detections, detections + 1);
  EXPECT_NEAR(lm.box.left, left - 100, 6.0f);
}

TEST_F(DlibAstronaut, RedetectsEveryNFramesWhenAsked) {
  detector_->set_redetect_every(4);
  Landmarks lm;
  bool tracked[10];
  for (bool& t : tracked) {
    ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
    ASSERT_TRUE(lm.success);
    t = lm.tracked;
  }
  detector_->set_redetect_every(0);
  // Frame 0 detects, 1-4 track, 5 detects (4 frames since the detection), 6-9 track.
  const bool expected[10] = {false, true, true, true, true, false, true, true, true, true};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(tracked[i], expected[i]) << "frame " << i;
}

// The face leaves the image (the next frame ends at x = 200, left of her nose, as if she
// had moved out over the right edge): the tracked box's centre is outside the image, so
// the detector re-detects instead of predicting.
TEST_F(DlibAstronaut, FaceLeavingTheImageForcesADetection) {
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(photo_, &lm).ok());
  GrayView right = photo_;
  right.width = 200;  // same rows and stride, narrower image
  const uint64_t left_before = detector_->stats().left_frame;
  const uint64_t detections = detector_->stats().detections;
  ASSERT_TRUE(detector_->Detect(right, &lm).ok());
  EXPECT_FALSE(lm.tracked);
  EXPECT_EQ(detector_->stats().left_frame, left_before + 1);
  EXPECT_EQ(detector_->stats().detections, detections + 1);
}

TEST_F(DlibAstronaut, RefusesFramesLargerThanInit) {
  std::vector<uint8_t> big(1000 * 700, 128);
  GrayView v;
  v.data = big.data();
  v.width = 1000;
  v.height = 700;
  v.stride_bytes = 1000;
  Landmarks lm;
  const Status st = detector_->Detect(v, &lm);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "1000x700"), nullptr) << st.message();
}

TEST_F(DlibAstronaut, NoFaceIsNotAnError) {
  std::vector<uint8_t> flat(320 * 240, 90);
  GrayView v;
  v.data = flat.data();
  v.width = 320;
  v.height = 240;
  v.stride_bytes = 320;
  Landmarks lm;
  ASSERT_TRUE(detector_->Detect(v, &lm).ok());
  EXPECT_FALSE(lm.success);
  EXPECT_TRUE(std::isnan(lm.x_px[0]));
}

// --- Detections computed ahead (DetectionAhead, what `myoface run --threads 2` uses) ---

// Frame i of a pan over the photo: a 448x448 window moving 1 px right per frame.
GrayView PanFrame(const GrayView& photo, int i) {
  GrayView v = photo;
  v.data = photo.data + 32 * photo.stride_bytes + 32 + i;
  v.width = 448;
  v.height = 448;
  v.frame = static_cast<uint64_t>(i);
  v.time_s = i / 30.0;
  return v;
}

// Test double of the pipelined run's detect-ahead stage: computes the detection when it
// is taken (on the same thread), records what was scheduled and taken, and can hand out
// a detection of other pixels under the asked frame's number.
class RecordingAhead final : public DetectionAhead {
 public:
  RecordingAhead() { ok_ = face_.Init(640, 640, 640, 0.0).ok(); }
  bool Take(const GrayView& frame, FaceDetection* out) override {
    taken.push_back(frame.frame);
    GrayView v = other ? *other : frame;
    v.frame = frame.frame;
    return face_.DetectPrimary(v, out).ok();
  }
  void Schedule(uint64_t frame) override { scheduled.push_back(frame); }
  bool ok() const { return ok_; }
  std::vector<uint64_t> taken, scheduled;
  const GrayView* other = nullptr;

 private:
  DlibFaceDetector face_;
  bool ok_ = false;
};

// Restores the shared detector's settings at the end of a test.
struct AheadGuard {
  DlibLandmarkDetector* d;
  ~AheadGuard() {
    d->set_detection_ahead(nullptr);
    d->set_redetect_every(0);
    d->Reset();
  }
};

// Runs frames 0..n-1 of the pan and returns their landmarks; `detected` gets the frames
// that ran a full detection.
std::vector<Landmarks> RunPan(DlibLandmarkDetector* d, const GrayView& photo, int n,
                              std::vector<uint64_t>* detected) {
  std::vector<Landmarks> out(static_cast<std::size_t>(n));
  d->Reset();
  for (int i = 0; i < n; ++i) {
    const uint64_t before = d->stats().detections;
    EXPECT_TRUE(d->Detect(PanFrame(photo, i), &out[static_cast<std::size_t>(i)]).ok());
    if (detected && d->stats().detections > before) detected->push_back(static_cast<uint64_t>(i));
  }
  return out;
}

bool SameLandmarks(const Landmarks& a, const Landmarks& b) {
  return a.success == b.success && a.tracked == b.tracked &&
         std::memcmp(a.x_px, b.x_px, sizeof(a.x_px)) == 0 &&
         std::memcmp(a.y_px, b.y_px, sizeof(a.y_px)) == 0 && a.detection_score == b.detection_score;
}

TEST_F(DlibAstronaut, ScheduleNamesTheFramesThatDetect) {
  AheadGuard guard{detector_};
  RecordingAhead ahead;
  ASSERT_TRUE(ahead.ok());
  detector_->set_redetect_every(5);
  detector_->set_detection_ahead(&ahead);
  std::vector<uint64_t> detected;
  RunPan(detector_, photo_, 20, &detected);
  // Detection on frame 0, then every 6th frame (5 tracked frames since the last one; the
  // same rule as RedetectsEveryNFramesWhenAsked).
  EXPECT_EQ(detected, (std::vector<uint64_t>{0, 6, 12, 18}));
  // Every detection was asked of the stage ahead...
  EXPECT_EQ(ahead.taken, detected);
  // ...and each one after the first was announced by the Schedule() after the frame before.
  ASSERT_EQ(ahead.scheduled.size(), 20u);
  for (uint64_t f : {6u, 12u, 18u}) EXPECT_EQ(ahead.scheduled[f - 1], f) << "frame " << f;
  // Between detections the schedule stays on the next one.
  for (int i = 0; i < 20; ++i) {
    const uint64_t next = (static_cast<uint64_t>(i) / 6 + 1) * 6;
    EXPECT_EQ(ahead.scheduled[static_cast<std::size_t>(i)], next) << "after frame " << i;
  }
}

TEST_F(DlibAstronaut, DetectionsTakenFromAheadGiveTheSameLandmarks) {
  AheadGuard guard{detector_};
  detector_->set_redetect_every(5);
  const std::vector<Landmarks> here = RunPan(detector_, photo_, 20, nullptr);
  RecordingAhead ahead;
  ASSERT_TRUE(ahead.ok());
  detector_->set_detection_ahead(&ahead);
  const uint64_t used_before = detector_->stats().detections_ahead;
  const std::vector<Landmarks> taken = RunPan(detector_, photo_, 20, nullptr);
  EXPECT_EQ(detector_->stats().detections_ahead - used_before, 4u);
  for (std::size_t i = 0; i < here.size(); ++i)
    EXPECT_TRUE(SameLandmarks(here[i], taken[i])) << "frame " << i;
}

TEST_F(DlibAstronaut, ADetectionOfOtherPixelsIsNotUsed) {
  AheadGuard guard{detector_};
  detector_->set_redetect_every(5);
  const std::vector<Landmarks> here = RunPan(detector_, photo_, 8, nullptr);
  // The stage hands out, under each asked frame's number, the detection of a frame 30 px
  // to the right (same size, different pixels: only the digest tells them apart).
  RecordingAhead ahead;
  ASSERT_TRUE(ahead.ok());
  const GrayView shifted = PanFrame(photo_, 30);
  ahead.other = &shifted;
  detector_->set_detection_ahead(&ahead);
  const uint64_t rejected = detector_->stats().ahead_rejected;
  const uint64_t used = detector_->stats().detections_ahead;
  const std::vector<Landmarks> got = RunPan(detector_, photo_, 8, nullptr);
  EXPECT_EQ(ahead.taken, (std::vector<uint64_t>{0, 6}));
  EXPECT_EQ(detector_->stats().ahead_rejected - rejected, 2u);
  EXPECT_EQ(detector_->stats().detections_ahead, used);
  for (std::size_t i = 0; i < here.size(); ++i)
    EXPECT_TRUE(SameLandmarks(here[i], got[i])) << "frame " << i;
}

TEST_F(DlibAstronaut, FaceDetectorAloneFindsTheSameFaceAsTheLandmarkDetector) {
  DlibFaceDetector face;
  ASSERT_TRUE(face.Init(640, 640, 640, 0.0).ok());
  FaceBox a[kMaxDetectedFaces], b[kMaxDetectedFaces];
  float sa[kMaxDetectedFaces], sb[kMaxDetectedFaces];
  int na = 0, nb = 0;
  ASSERT_TRUE(face.DetectFaces(photo_, a, sa, kMaxDetectedFaces, &na).ok());
  ASSERT_TRUE(detector_->DetectFaces(photo_, b, sb, kMaxDetectedFaces, &nb).ok());
  ASSERT_GE(na, 1);
  ASSERT_EQ(na, nb);
  for (int i = 0; i < na; ++i) {
    EXPECT_EQ(a[i].left, b[i].left);
    EXPECT_EQ(a[i].top, b[i].top);
    EXPECT_EQ(a[i].width, b[i].width);
    EXPECT_EQ(sa[i], sb[i]);
  }
  FaceDetection primary;
  ASSERT_TRUE(face.DetectPrimary(photo_, &primary).ok());
  EXPECT_TRUE(primary.found);
  EXPECT_EQ(primary.box.left, a[0].left);
  EXPECT_EQ(primary.digest, FrameDigest(photo_));
  EXPECT_NE(primary.digest, FrameDigest(PanFrame(photo_, 0)));
  // Her face is inside the rectangle read off the photo by eye (file top).
  EXPECT_GE(primary.box.left, kFaceLeft - 20);
  EXPECT_LE(primary.box.left + primary.box.width, kFaceRight + 20);
  // Not initialised: an error, not a crash.
  DlibFaceDetector raw;
  int n = 5;
  EXPECT_FALSE(raw.DetectFaces(photo_, a, sa, kMaxDetectedFaces, &n).ok());
  EXPECT_EQ(n, 0);
}

TEST(FrameDigest, EveryPixelAndTheSizeCountTheStrideDoesNot) {
  std::vector<uint8_t> a(64 * 10, 7), b(80 * 10, 9);
  GrayView va{a.data(), 61, 10, 64};  // 61: the tail bytes after the 8-byte words count too
  GrayView vb{b.data(), 61, 10, 80};
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 61; ++c) b[static_cast<std::size_t>(r * 80 + c)] = 7;
  EXPECT_EQ(FrameDigest(va), FrameDigest(vb)) << "same pixels, other stride";
  for (int r : {0, 9})
    for (int c : {0, 7, 8, 60}) {
      uint8_t& px = b[static_cast<std::size_t>(r * 80 + c)];
      px = 8;
      EXPECT_NE(FrameDigest(va), FrameDigest(vb)) << "pixel " << r << "," << c;
      px = 7;
    }
  GrayView narrower = va;
  narrower.width = 60;
  EXPECT_NE(FrameDigest(va), FrameDigest(narrower));
}

TEST(DlibDetector, MissingModelIsAClearError) {
  if (!DlibSupportBuiltIn()) GTEST_SKIP() << "built without dlib";
  DlibDetectorOptions options;
  options.model_path = "/nonexistent/model.dat";
  DlibLandmarkDetector det(options);
  const Status st = det.Init(640, 480);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(std::strstr(st.message(), "/nonexistent/model.dat"), nullptr) << st.message();
  GrayView v;
  Landmarks lm;
  EXPECT_FALSE(det.Detect(v, &lm).ok());
}

}  // namespace
}  // namespace myoface::platform
