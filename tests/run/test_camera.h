#pragma once
// TestCamera (tests and benchmarks only): a FrameSource that behaves like a camera. From
// the first Next() on, a clock thread makes frame k at start + k / fps, whether or not
// anybody reads it; Next()
// returns the newest frame not delivered yet and waits for the next tick when there is
// none. A frame replaced by a newer one before it was read is dropped and counted, as a
// camera's queue drops it. The frames' pixels cycle through a clip held in memory, so a
// frame cannot be read twice and nothing about it is known before its tick.
// Plus LiveClip: 640x480 frames made from the astronaut photo (python3-skimage) placed at
// given offsets, so a test says where the face is and where it jumps.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "myoface/platform/input/image_source.h"
#include "myoface/runtime/frame_source.h"

namespace myoface::test {

/// One gray frame in memory.
struct ClipFrame {
  std::vector<uint8_t> pixels;
  int width = 0, height = 0;
};

/// The astronaut photo (512x512 gray) loaded once; empty when it cannot be read.
inline const ClipFrame& AstronautGray() {
  static const ClipFrame photo = [] {
    ClipFrame f;
    platform::ImageSourceOptions io;
    platform::ImageSource src("/usr/lib/python3/dist-packages/skimage/data/astronaut.png", io);
    if (!src.Open().ok()) return f;
    GrayView v;
    Status why;
    if (src.Next(&v, &why) != FrameResult::kFrame) return f;
    f.width = v.width;
    f.height = v.height;
    f.pixels.resize(static_cast<size_t>(v.width) * static_cast<size_t>(v.height));
    for (int r = 0; r < v.height; ++r)
      std::copy(v.data + static_cast<size_t>(r) * static_cast<size_t>(v.stride_bytes),
                v.data + static_cast<size_t>(r) * static_cast<size_t>(v.stride_bytes) + v.width,
                f.pixels.begin() + static_cast<long>(r) * v.width);
    src.Close();
    return f;
  }();
  return photo;
}

/// A 640x480 frame: the photo with its top-left corner at (ox, oy), on a gray background;
/// `show_photo` false = the background only (the face gone).
inline ClipFrame PhotoAt(float ox, float oy, bool show_photo = true) {
  const ClipFrame& photo = AstronautGray();
  ClipFrame f;
  f.width = 640;
  f.height = 480;
  f.pixels.assign(640 * 480, 100);
  if (!show_photo || photo.pixels.empty()) return f;
  const int dx = static_cast<int>(ox), dy = static_cast<int>(oy);
  for (int y = 0; y < f.height; ++y) {
    const int sy = y - dy;
    if (sy < 0 || sy >= photo.height) continue;
    for (int x = 0; x < f.width; ++x) {
      const int sx = x - dx;
      if (sx >= 0 && sx < photo.width)
        f.pixels[static_cast<size_t>(y) * 640 + static_cast<size_t>(x)] =
            photo.pixels[static_cast<size_t>(sy) * static_cast<size_t>(photo.width) +
                         static_cast<size_t>(sx)];
    }
  }
  return f;
}

/// A GrayView of a ClipFrame, numbered.
inline GrayView ViewOf(const ClipFrame& f, uint64_t number, double time_s) {
  GrayView v;
  v.data = f.pixels.data();
  v.width = f.width;
  v.height = f.height;
  v.stride_bytes = f.width;
  v.frame = number;
  v.time_s = time_s;
  return v;
}

/// See the file comment. `total` frames are made, then Next() returns kEnd.
class TestCamera final : public FrameSource {
 public:
  TestCamera(const std::vector<ClipFrame>* clip, double fps, uint64_t total)
      : clip_(clip), fps_(fps), total_(total) {}
  ~TestCamera() override { Close(); }

  Status Open() override {
    Close();
    if (clip_->empty()) return Status::Error(StatusCode::kNotFound, "test camera: empty clip");
    std::lock_guard<std::mutex> lock(mu_);
    made_ = 0;
    delivered_ = 0;
    dropped_ = 0;
    max_age_s_ = 0;
    stop_ = false;
    started_ = false;
    return Status::Ok();
  }

  FrameResult Next(GrayView* view, Status*) override {
    std::unique_lock<std::mutex> lock(mu_);
    if (!started_) {
      // The clock starts with the first request, as a camera streams from its first
      // queued request (and a test's model loading is not a backlog of dropped frames).
      started_ = true;
      start_ = Clock::now();
      clock_ = std::thread([this] { Tick(); });
    }
    cv_.wait(lock, [this] { return stop_ || made_ > delivered_ || made_ >= total_; });
    if (made_ <= delivered_) return FrameResult::kEnd;
    const uint64_t k = made_ - 1;  // the newest
    dropped_ += k - delivered_;    // the ones it replaced, never read
    delivered_ = made_;
    const auto tick = start_ + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(static_cast<double>(k) / fps_));
    max_age_s_ = std::max(max_age_s_, std::chrono::duration<double>(Clock::now() - tick).count());
    *view = ViewOf((*clip_)[k % clip_->size()], k, static_cast<double>(k) / fps_);
    return FrameResult::kFrame;
  }

  void Close() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    if (clock_.joinable()) clock_.join();
  }
  const char* Describe() const override { return "test camera"; }
  bool live() const override { return true; }
  uint64_t dropped_frames() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return dropped_;
  }
  /// Largest delay between a frame's tick and Next() returning it, seconds.
  double max_age_s() const {
    std::lock_guard<std::mutex> lock(mu_);
    return max_age_s_;
  }

 private:
  using Clock = std::chrono::steady_clock;
  void Tick() {
    std::unique_lock<std::mutex> lock(mu_);
    for (uint64_t k = 0; k < total_ && !stop_; ++k) {
      const auto at = start_ + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(static_cast<double>(k) / fps_));
      if (cv_.wait_until(lock, at, [this] { return stop_; })) break;
      made_ = k + 1;
      cv_.notify_all();
    }
    cv_.notify_all();  // the last tick passed: Next() ends once it has been read
  }

  const std::vector<ClipFrame>* clip_;
  double fps_;
  uint64_t total_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::thread clock_;
  Clock::time_point start_;
  uint64_t made_ = 0, delivered_ = 0, dropped_ = 0;
  double max_age_s_ = 0;
  bool stop_ = false;
  bool started_ = false;
};

}  // namespace myoface::test
