#pragma once
// Test doubles for the run loop (hardware is absent in CI): a scripted FrameSource that
// fails, stalls and disappears on cue, and a LandmarkDetector that returns landmarks
// projected from the default rig, so the whole loop runs without a camera or dlib.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "myoface/rigc/rig_file.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/frame_source.h"
#include "myoface/runtime/landmark_detector.h"
#include "myoface/runtime/rig_solver_binding.h"

namespace myoface::test {

/// The whole text of a file ("" when it cannot be read).
inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Loads the compiled-in default rig.
inline Status LoadDefaultRig(rigc::LoadedRig* out) {
  std::size_t size = 0;
  const uint8_t* blob = DefaultRigBlob(&size);
  return rigc::LoadRigBlob(std::vector<uint8_t>(blob, blob + size), "default rig", out);
}

/// Landmarks of `rig` posed by contractions `c`, seen frontally: x = cx + s*X,
/// y = cy - s*Y (image rows grow downwards, model y grows upwards).
inline Landmarks ProjectRig(const Rig& rig, const std::vector<float>& c, float scale_px, float cx,
                            float cy) {
  std::vector<uint8_t> buf(RigSolverBinding::ArenaBytes(rig));
  Arena arena(buf.data(), buf.size());
  RigSolverBinding binding;
  Landmarks lm;
  if (!binding.Init(rig, &arena).ok()) return lm;
  const SolverModel& m = binding.model();
  std::vector<float> xyz(static_cast<std::size_t>(m.num_points) * 3);
  binding.Evaluate(c.data(), xyz.data(), nullptr);
  lm.count = 68;
  for (int k = 0; k < 68; ++k) {
    lm.x_px[k] = lm.y_px[k] = std::nanf("");
    lm.confidence[k] = 0;
  }
  for (int k = 0; k < m.num_points; ++k) {
    int ib = m.landmark_index[k];
    if (ib < 0 || ib >= 68) continue;
    lm.x_px[ib] = cx + scale_px * xyz[static_cast<std::size_t>(k) * 3];
    lm.y_px[ib] = cy - scale_px * xyz[static_cast<std::size_t>(k) * 3 + 1];
    lm.confidence[ib] = 1;
  }
  lm.success = true;
  lm.image_width = 640;
  lm.image_height = 480;
  return lm;
}

/// What the scripted source does on one call of Next().
enum class Cue { kFrame, kRetry, kSkip, kLost, kEnd };

/// A FrameSource driven by a script; Open() can be made to fail a number of times.
class ScriptedSource final : public FrameSource {
 public:
  explicit ScriptedSource(std::vector<Cue> script) : script_(std::move(script)) {
    pixels_.assign(64 * 48, 128);
  }
  Status Open() override {
    ++opens_;
    if (fail_opens_ > 0) {
      --fail_opens_;
      return Status::Error(StatusCode::kUnavailable, "scripted camera: not there");
    }
    open_ = true;
    return Status::Ok();
  }
  FrameResult Next(GrayView* view, Status* why) override {
    if (!open_) {
      *why = Status::Error(StatusCode::kInternal, "Next() on a closed source");
      return FrameResult::kFatal;
    }
    Cue cue = pos_ < script_.size() ? script_[pos_] : Cue::kEnd;
    ++pos_;
    switch (cue) {
      case Cue::kFrame:
        view->data = pixels_.data();
        view->width = 64;
        view->height = 48;
        view->stride_bytes = 64;
        view->frame = frames_;
        view->time_s = frames_ / 30.0;
        ++frames_;
        return FrameResult::kFrame;
      case Cue::kRetry:
        *why = Status::Error(StatusCode::kUnavailable, "scripted camera: stalled");
        return FrameResult::kRetry;
      case Cue::kSkip:
        *why = Status::Error(StatusCode::kCorrupt, "scripted camera: bad frame");
        return FrameResult::kSkipped;
      case Cue::kLost:
        open_ = false;
        *why = Status::Error(StatusCode::kUnavailable, "scripted camera: unplugged");
        return FrameResult::kFatal;
      case Cue::kEnd:
        return FrameResult::kEnd;
    }
    return FrameResult::kEnd;
  }
  void Close() override { open_ = false; }
  const char* Describe() const override { return "scripted camera"; }

  int fail_opens_ = 0;  ///< Open() fails this many more times.
  int opens_ = 0;       ///< Open() calls so far.

 private:
  std::vector<Cue> script_;
  std::size_t pos_ = 0;
  uint64_t frames_ = 0;
  bool open_ = false;
  std::vector<uint8_t> pixels_;
};

/// A LandmarkDetector returning a fixed list of landmark frames in turn (cycling).
class ScriptedDetector final : public LandmarkDetector {
 public:
  explicit ScriptedDetector(std::vector<Landmarks> frames) : frames_(std::move(frames)) {}
  Status Init(int, int) override { return Status::Ok(); }
  Status Detect(const GrayView&, Landmarks* out) override {
    *out = frames_[next_ % frames_.size()];
    ++next_;
    return Status::Ok();
  }
  void Reset() override { ++resets_; }
  int resets_ = 0;

 private:
  std::vector<Landmarks> frames_;
  std::size_t next_ = 0;
};

}  // namespace myoface::test
