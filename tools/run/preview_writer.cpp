#include "preview_writer.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>

#include "myoface/render/rig_render.h"

namespace myoface::run {
namespace {

constexpr int kPanel = 480;  // each panel is kPanel x kPanel pixels

void Dot(uint8_t* rgb, int w, int h, int cx, int cy, int r, uint8_t cr, uint8_t cg, uint8_t cb) {
  for (int y = cy - r; y <= cy + r; ++y)
    for (int x = cx - r; x <= cx + r; ++x)
      if (x >= 0 && y >= 0 && x < w && y < h &&
          (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) {
        uint8_t* p = rgb + (static_cast<std::size_t>(y) * w + x) * 3;
        p[0] = cr;
        p[1] = cg;
        p[2] = cb;
      }
}

}  // namespace

Status PreviewWriter::Init(const std::string& dir, const Rig& rig, int max_width, int max_height,
                           int every) {
  if (every < 1)
    return Status::Error(StatusCode::kInvalidArgument, "preview every %d frames: must be >= 1",
                         every);
  every_ = every;
  struct stat st;
  if (stat(dir.c_str(), &st) != 0) {
    if (mkdir(dir.c_str(), 0755) != 0)
      return Status::Error(StatusCode::kIoError, "preview directory %s: %s", dir.c_str(),
                           std::strerror(errno));
  } else if (!S_ISDIR(st.st_mode)) {
    return Status::Error(StatusCode::kInvalidArgument, "preview path %s is not a directory",
                         dir.c_str());
  }
  if (access(dir.c_str(), W_OK) != 0)
    return Status::Error(StatusCode::kIoError, "preview directory %s is not writable: %s",
                         dir.c_str(), std::strerror(errno));
  dir_ = dir;
  rig_ = &rig;
  max_w_ = max_width;
  max_h_ = max_height;
  canvas_.Reset(2 * kPanel, kPanel, {0, 0, 0});
  return Status::Ok();
}

Status PreviewWriter::Write(const GrayView* image, const Landmarks& lm, const FaceState& state,
                            const float* deformed_xyz) {
  const int W = 2 * kPanel, H = kPanel;
  std::fill(canvas_.rgb.begin(), canvas_.rgb.end(), 0);
  // Left panel: the input around the face (the landmarks' box with a margin; the whole
  // frame when there is no face), with the landmarks drawn (green = tracked, yellow =
  // detected), so a bad detection is visible at once.
  int src_w = image && !image->empty() ? image->width : std::max(1, lm.image_width);
  int src_h = image && !image->empty() ? image->height : std::max(1, lm.image_height);
  float x0 = 0, y0 = 0, span = static_cast<float>(std::max(src_w, src_h));
  if (lm.success) {
    float lx = 1e30f, ly = 1e30f, hx = -1e30f, hy = -1e30f;
    for (int k = 0; k < lm.count; ++k) {
      if (!std::isfinite(lm.x_px[k]) || !std::isfinite(lm.y_px[k])) continue;
      lx = std::min(lx, lm.x_px[k]);
      hx = std::max(hx, lm.x_px[k]);
      ly = std::min(ly, lm.y_px[k]);
      hy = std::max(hy, lm.y_px[k]);
    }
    if (hx > lx && hy > ly) {
      span = 1.8f * std::max(hx - lx, hy - ly);
      x0 = 0.5f * (lx + hx) - 0.5f * span;
      y0 = 0.5f * (ly + hy) - 0.5f * span;
    }
  }
  float scale = kPanel / span;  // panel pixels per source pixel
  if (image && !image->empty()) {
    for (int y = 0; y < kPanel; ++y) {
      int sy = static_cast<int>(std::floor(y0 + y / scale));
      if (sy < 0 || sy >= image->height) continue;
      const uint8_t* row = image->data + static_cast<std::size_t>(sy) * image->stride_bytes;
      for (int x = 0; x < kPanel; ++x) {
        int sx = static_cast<int>(std::floor(x0 + x / scale));
        if (sx < 0 || sx >= image->width) continue;
        uint8_t* p = canvas_.rgb.data() + (static_cast<std::size_t>(y) * W + x) * 3;
        p[0] = p[1] = p[2] = row[sx];
      }
    }
  }
  if (lm.success) {
    for (int k = 0; k < lm.count; ++k) {
      if (!std::isfinite(lm.x_px[k]) || !std::isfinite(lm.y_px[k])) continue;
      int x = static_cast<int>((lm.x_px[k] - x0) * scale);
      int y = static_cast<int>((lm.y_px[k] - y0) * scale);
      if (x >= kPanel) continue;
      Dot(canvas_.rgb.data(), W, H, x, y, 3, lm.tracked ? 40 : 255, 255, lm.tracked ? 40 : 0);
    }
    // Pupils found in the image: red, larger than a landmark.
    for (const EyeState* e : {&state.eye_left, &state.eye_right}) {
      if (!e->pupil_found) continue;
      const int x = static_cast<int>((e->pupil_x_px - x0) * scale);
      const int y = static_cast<int>((e->pupil_y_px - y0) * scale);
      if (x >= 0 && x < kPanel) Dot(canvas_.rgb.data(), W, H, x, y, 5, 255, 30, 30);
    }
  }
  // Right panel: the deformed rig, rendered frontal with the solved head rotation.
  // (The renderer poses the rig itself from the contractions; it allocates, which is
  // one reason previews are every N frames and never on by default.)
  (void)deformed_xyz;
  render::RigRenderOptions ro;
  ro.width = kPanel;
  ro.height = kPanel;
  ro.yaw_deg = state.pose.yaw_deg;
  ro.pitch_deg = state.pose.pitch_deg;
  // The rig's eyes look where the person's do (both eyes share one turn: their mean).
  const EyeState* eyes[2] = {&state.eye_left, &state.eye_right};
  int gazing = 0;
  for (const EyeState* e : eyes) {
    if (!e->gaze_valid) continue;
    ro.gaze_yaw_deg += e->gaze_yaw_deg;
    ro.gaze_pitch_deg += e->gaze_pitch_deg;
    ++gazing;
  }
  if (gazing > 0) {
    ro.gaze_yaw_deg /= gazing;
    ro.gaze_pitch_deg /= gazing;
  }
  Status rs = render::RenderRig(*rig_, state.contraction, ro, &render_);
  if (!rs.ok()) return rs;
  for (int y = 0; y < kPanel; ++y)
    std::memcpy(canvas_.rgb.data() + (static_cast<std::size_t>(y) * W + kPanel) * 3,
                render_.At(0, y), static_cast<std::size_t>(kPanel) * 3);
  char name[64];
  std::snprintf(name, sizeof(name), "/preview_%06llu.png",
                static_cast<unsigned long long>(lm.frame));
  last_path_ = dir_ + name;
  return render::WritePng(canvas_, last_path_);
}

Status PreviewWriter::Consume(const StreamFrame& frame) {
  if (frame.state == nullptr || frame.landmarks == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "a frame without a FaceState or landmarks");
  if (consumed_++ % static_cast<uint64_t>(every_) != 0) return Status::Ok();
  ++counters_.frames;
  Status st = Write(frame.image, *frame.landmarks, *frame.state, frame.deformed_xyz);
  if (st.ok()) {
    ++counters_.units;
  } else {
    ++counters_.errors;
  }
  return st;
}

void PreviewWriter::PrintSummary(std::FILE* out) const {
  std::fprintf(out, "preview: %llu images written to %s, %llu failed\n",
               static_cast<unsigned long long>(counters_.units), dir_.c_str(),
               static_cast<unsigned long long>(counters_.errors));
}

}  // namespace myoface::run
