#include "myoface/runtime/pupil_locator.h"

#include <algorithm>
#include <cmath>

#include "myoface/core/ibug68.h"

namespace myoface {
namespace {

// Bilinear grey level at (x, y), pixel centres at integer coordinates; clamped at edges.
float Sample(const GrayView& im, float x, float y) {
  x = std::max(0.0f, std::min(x, static_cast<float>(im.width - 1)));
  y = std::max(0.0f, std::min(y, static_cast<float>(im.height - 1)));
  const int x0 = std::min(static_cast<int>(x), im.width - 2 < 0 ? 0 : im.width - 2);
  const int y0 = std::min(static_cast<int>(y), im.height - 2 < 0 ? 0 : im.height - 2);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const float fx = x - x0, fy = y - y0;
  const uint8_t* r0 = im.data + static_cast<long>(y0) * im.stride_bytes;
  const uint8_t* r1 = im.data + static_cast<long>(y1) * im.stride_bytes;
  const float top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

// Even-odd point-in-polygon test.
bool Inside(const float* xs, const float* ys, int n, float x, float y) {
  bool in = false;
  for (int i = 0, j = n - 1; i < n; j = i++) {
    if ((ys[i] > y) != (ys[j] > y) && x < (xs[j] - xs[i]) * (y - ys[i]) / (ys[j] - ys[i]) + xs[i]) {
      in = !in;
    }
  }
  return in;
}

// The subject's left eye, then the right (each a closed contour of six points).
constexpr int kFirstPoint[2] = {kIbugEyeLeft.first, kIbugEyeRight.first};

}  // namespace

void PupilLocator::Locate(const GrayView& image, Landmarks* lm) {
  for (int e = 0; e < 2; ++e) {
    lm->pupil_found[e] = false;
    lm->pupil_x_px[e] = 0.0f;
    lm->pupil_y_px[e] = 0.0f;
  }
  if (image.empty() || image.width < 2 || image.height < 2 || !lm->success ||
      lm->count < kIbugPoints)
    return;
  for (int e = 0; e < 2; ++e) {
    float x = 0.0f, y = 0.0f;
    if (LocateEye(image, *lm, kFirstPoint[e], &x, &y)) {
      lm->pupil_found[e] = true;
      lm->pupil_x_px[e] = x;
      lm->pupil_y_px[e] = y;
    }
  }
}

float PupilLocator::Objective(int cx, int cy) const {
  float sum = 0.0f;
  const float fx = static_cast<float>(cx), fy = static_cast<float>(cy);
  for (int i = 0; i < num_gradients_; ++i) {
    const float dx = px_[i] - fx, dy = py_[i] - fy;
    const float n2 = dx * dx + dy * dy;
    if (n2 == 0.0f) continue;
    const float dot = dx * gx_[i] + dy * gy_[i];
    if (dot > 0.0f) sum += dot * dot / n2;  // (d/|d| . g)^2 for gradients pointing away from c
  }
  // Timm & Barth's prior: the pupil is dark (inverted, blurred grey level at c).
  return (255.0f - smooth_[cy * kPatchColumns + cx]) * sum;
}

bool PupilLocator::LocateEye(const GrayView& image, const Landmarks& lm, int first, float* out_x,
                             float* out_y) {
  float xs[6], ys[6];
  for (int i = 0; i < 6; ++i) {
    const int k = first + i;
    if (!(lm.confidence[k] > 0.0f) || !std::isfinite(lm.x_px[k]) || !std::isfinite(lm.y_px[k]))
      return false;
    xs[i] = lm.x_px[k];
    ys[i] = lm.y_px[k];
  }
  const float width = std::hypot(xs[3] - xs[0], ys[3] - ys[0]);
  // A region of a few pixels has no iris edge to speak of.
  if (!(width >= 6.0f)) return false;
  float xmin = xs[0], xmax = xs[0], ymin = ys[0], ymax = ys[0], cy = 0.0f;
  for (int i = 0; i < 6; ++i) {
    xmin = std::min(xmin, xs[i]);
    xmax = std::max(xmax, xs[i]);
    ymin = std::min(ymin, ys[i]);
    ymax = std::max(ymax, ys[i]);
    cy += ys[i] / 6.0f;
  }
  // Patch: the corners' span across, and at least +-0.25 width about the eye's centre line
  // down (the iris reaches under the lids), square pixels.
  const float step = (xmax - xmin) / static_cast<float>(kPatchColumns - 1);
  if (!(step > 0.0f)) return false;
  const float top = std::min(ymin, cy - 0.25f * width), bottom = std::max(ymax, cy + 0.25f * width);
  rows_ = std::min(kMaxPatchRows, static_cast<int>((bottom - top) / step) + 1);
  const float y0 = 0.5f * (top + bottom) - 0.5f * step * (rows_ - 1);
  if (xmin < 0.0f || ymin < 0.0f || xmax > image.width - 1 || ymax > image.height - 1) return false;
  // Outline in patch coordinates (the gradient mask is the outline grown by 15 % about its
  // centre: the iris edge where the lids meet it, not the skin beyond).
  float pxs[6], pys[6], gxs[6], gys[6], mx = 0.0f, my = 0.0f;
  for (int i = 0; i < 6; ++i) {
    pxs[i] = (xs[i] - xmin) / step;
    pys[i] = (ys[i] - y0) / step;
    mx += pxs[i] / 6.0f;
    my += pys[i] / 6.0f;
  }
  for (int i = 0; i < 6; ++i) {
    gxs[i] = mx + 1.15f * (pxs[i] - mx);
    gys[i] = my + 1.15f * (pys[i] - my);
  }
  const int C = kPatchColumns, n = rows_ * C;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < C; ++c) patch_[r * C + c] = Sample(image, xmin + c * step, y0 + r * step);
  }
  // 3 x 3 binomial blur (edges clamped): less pixel noise in the gradients and the prior.
  for (int r = 0; r < rows_; ++r) {
    const int ru = std::max(0, r - 1), rd = std::min(rows_ - 1, r + 1);
    for (int c = 0; c < C; ++c) {
      const int cl = std::max(0, c - 1), cr = std::min(C - 1, c + 1);
      auto row = [&](int rr) {
        return patch_[rr * C + cl] + 2.0f * patch_[rr * C + c] + patch_[rr * C + cr];
      };
      smooth_[r * C + c] = (row(ru) + 2.0f * row(r) + row(rd)) / 16.0f;
    }
  }
  // Gradients inside the grown outline; keep those above mean + 0.3 sd of their magnitude
  // (Timm & Barth's dynamic threshold), as unit vectors.
  num_gradients_ = 0;
  int candidates = 0;
  double sum = 0.0, sum2 = 0.0;
  for (int r = 1; r + 1 < rows_; ++r) {
    for (int c = 1; c + 1 < C; ++c) {
      const int i = r * C + c;
      candidate_[i] = Inside(pxs, pys, 6, static_cast<float>(c), static_cast<float>(r));
      candidates += candidate_[i];
      if (!Inside(gxs, gys, 6, static_cast<float>(c), static_cast<float>(r))) continue;
      const float gx = 0.5f * (smooth_[i + 1] - smooth_[i - 1]);
      const float gy = 0.5f * (smooth_[i + C] - smooth_[i - C]);
      const float mag = std::sqrt(gx * gx + gy * gy);
      px_[num_gradients_] = static_cast<float>(c);
      py_[num_gradients_] = static_cast<float>(r);
      gx_[num_gradients_] = gx;
      gy_[num_gradients_] = gy;
      ++num_gradients_;
      sum += mag;
      sum2 += static_cast<double>(mag) * mag;
    }
  }
  for (int c = 0; c < C; ++c) {
    candidate_[c] = 0;
    candidate_[(rows_ - 1) * C + c] = 0;
  }
  for (int r = 0; r < rows_; ++r) {
    candidate_[r * C] = 0;
    candidate_[r * C + C - 1] = 0;
  }
  // A (nearly) closed eye leaves no room for a pupil.
  if (candidates < 4 || num_gradients_ < 8) return false;
  const double mean = sum / num_gradients_;
  const double sd = std::sqrt(std::max(0.0, sum2 / num_gradients_ - mean * mean));
  const float threshold = static_cast<float>(mean + 0.3 * sd);
  int kept = 0;
  for (int i = 0; i < num_gradients_; ++i) {
    const float mag = std::sqrt(gx_[i] * gx_[i] + gy_[i] * gy_[i]);
    if (!(mag > threshold) || !(mag > 0.0f)) continue;
    px_[kept] = px_[i];
    py_[kept] = py_[i];
    gx_[kept] = gx_[i] / mag;
    gy_[kept] = gy_[i] / mag;
    ++kept;
  }
  num_gradients_ = kept;
  if (num_gradients_ < 4) return false;
  // Every other candidate first, then the best one's 3 x 3 neighbourhood.
  float best = -1.0f;
  int bx = -1, by = -1;
  for (int r = 1; r + 1 < rows_; r += 2) {
    for (int c = 1; c + 1 < C; c += 2) {
      if (!candidate_[r * C + c]) continue;
      const float f = Objective(c, r);
      if (f > best) {
        best = f;
        bx = c;
        by = r;
      }
    }
  }
  if (bx < 0) {  // an outline too thin for the coarse grid
    for (int i = 0; i < n; ++i) {
      if (!candidate_[i]) continue;
      const float f = Objective(i % C, i / C);
      if (f > best) {
        best = f;
        bx = i % C;
        by = i / C;
      }
    }
  }
  if (bx < 0 || !(best > 0.0f)) return false;
  const int cx0 = bx, cy0 = by;
  for (int r = std::max(1, cy0 - 1); r <= std::min(rows_ - 2, cy0 + 1); ++r) {
    for (int c = std::max(1, cx0 - 1); c <= std::min(C - 2, cx0 + 1); ++c) {
      const float f = Objective(c, r);
      if (f > best) {
        best = f;
        bx = c;
        by = r;
      }
    }
  }
  // Sub-pixel: a parabola through the objective at the best pixel and its neighbours.
  auto vertex = [](float fm, float f0, float fp) {
    const float den = fm - 2.0f * f0 + fp;
    return den < 0.0f ? std::max(-0.5f, std::min(0.5f, 0.5f * (fm - fp) / den)) : 0.0f;
  };
  float sx = 0.0f, sy = 0.0f;
  if (bx >= 2 && bx + 2 < C) sx = vertex(Objective(bx - 1, by), best, Objective(bx + 1, by));
  if (by >= 2 && by + 2 < rows_) sy = vertex(Objective(bx, by - 1), best, Objective(bx, by + 1));
  *out_x = xmin + (bx + sx) * step;
  *out_y = y0 + (by + sy) * step;
  return true;
}

}  // namespace myoface
