#pragma once
// PreviewWriter: `--preview DIR --preview-every N` — a PNG per N frames showing the input
// frame with its landmarks (left) beside the deformed rig rendered in the solved head
// pose (right), so a person can check at a glance what the tracker and solver see.
// Buffers are sized at Init for the largest frame; writing a PNG (stb_image_write)
// allocates inside stb, which is why previews are every N frames and off by default.
#include <cstdint>
#include <string>
#include <vector>

#include "myoface/core/face_state.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"
#include "myoface/render/rasterizer.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/gray_view.h"
#include "myoface/runtime/rig.h"

namespace myoface::run {

/// Writes preview PNGs into one directory; as a FrameSink, one per `every` frames.
class PreviewWriter final : public FrameSink {
 public:
  /// Checks that `dir` exists (creating it if needed) and is writable; sizes the canvas
  /// for frames up to max_width x max_height. `every`: a preview per that many frames
  /// consumed (the first frame, then every N-th).
  Status Init(const std::string& dir, const Rig& rig, int max_width, int max_height, int every = 1);
  /// Composes and writes `<dir>/preview_<frame>.png`. `image` may be null (landmark
  /// input): the left panel then shows the landmarks on black.
  Status Write(const GrayView* image, const Landmarks& landmarks, const FaceState& state,
               const float* deformed_xyz);
  /// Path of the last PNG written.
  const std::string& last_path() const { return last_path_; }

  // FrameSink
  const char* name() const override { return "preview"; }
  SinkKind kind() const override { return SinkKind::kFile; }
  bool wants_image() const override { return true; }
  Status Consume(const StreamFrame& frame) override;
  SinkCounters counters() const override { return counters_; }
  void PrintSummary(std::FILE* out) const override;

 private:
  std::string dir_;
  const Rig* rig_ = nullptr;
  int max_w_ = 0, max_h_ = 0;
  render::RgbImage canvas_;  // (2*panel) x panel
  render::RgbImage render_;  // the rig panel
  std::string last_path_;
  int every_ = 1;
  uint64_t consumed_ = 0;
  SinkCounters counters_;
};

}  // namespace myoface::run
