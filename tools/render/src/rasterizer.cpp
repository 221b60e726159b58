#include "myoface/render/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include "myoface/core/math_constants.h"

namespace myoface::render {
namespace {

// Top-left rule for the edge from a to b (screen y down, counter-clockwise on screen
// after orienting every triangle the same way): top edges and left edges own the pixels
// exactly on them.
bool TopLeft(double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  return (dy == 0 && dx < 0) || dy > 0;
}

void Blend(uint8_t* px, std::array<uint8_t, 3> c) {
  px[0] = c[0];
  px[1] = c[1];
  px[2] = c[2];
}

}  // namespace

void RgbImage::Reset(int w, int h, std::array<uint8_t, 3> fill) {
  width = w;
  height = h;
  rgb.assign(static_cast<size_t>(w) * h * 3, 0);
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill[0];
    rgb[i + 1] = fill[1];
    rgb[i + 2] = fill[2];
  }
}

std::array<double, 3> View::ToCamera(const float p[3]) const {
  const double cy_ = std::cos(yaw_deg * kDegToRad), sy = std::sin(yaw_deg * kDegToRad);
  const double cp = std::cos(pitch_deg * kDegToRad), sp = std::sin(pitch_deg * kDegToRad);
  // Yaw about y: positive turns +z (the face front) towards +x (the viewer's right).
  const double x1 = cy_ * p[0] + sy * p[2];
  const double z1 = -sy * p[0] + cy_ * p[2];
  // Pitch about x: positive turns +z up towards +y.
  const double y2 = cp * p[1] + sp * z1;
  const double z2 = -sp * p[1] + cp * z1;
  return {x1, y2, z2};
}

std::array<double, 3> View::Project(const float p[3]) const {
  const auto c = ToCamera(p);
  return {cx + scale * c[0], cy - scale * c[1], c[2]};
}

View FitView(const float* xyz, size_t n, int width, int height, double yaw_deg, double pitch_deg,
             double fill) {
  View v;
  v.yaw_deg = yaw_deg;
  v.pitch_deg = pitch_deg;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (size_t i = 0; i < n; ++i) {
    const auto c = v.ToCamera(xyz + 3 * i);
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min(lo[a], c[a]);
      hi[a] = std::max(hi[a], c[a]);
    }
  }
  if (n == 0) lo[0] = lo[1] = -1, hi[0] = hi[1] = 1;
  const double span = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-9});
  v.scale = fill * std::min(width, height) / span;
  v.cx = 0.5 * width - v.scale * 0.5 * (lo[0] + hi[0]);
  v.cy = 0.5 * height + v.scale * 0.5 * (lo[1] + hi[1]);
  return v;
}

Status Rasterizer::DrawMesh(const float* xyz, size_t nv, const uint32_t* tris, size_t nt,
                            const float* vertex_rgb, const View& view, const ShadeOptions& opt,
                            RgbImage* image) {
  if (image->width <= 0 || image->height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "render: image size %dx%d", image->width,
                         image->height);
  }
  for (size_t i = 0; i < nv * 3; ++i) {
    if (!std::isfinite(xyz[i])) {
      return Status::Error(StatusCode::kInvalidArgument, "render: vertex %zu is not finite", i / 3);
    }
  }
  for (size_t i = 0; i < nt * 3; ++i) {
    if (tris[i] >= nv) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "render: triangle %zu uses vertex %u of %zu", i / 3, tris[i], nv);
    }
  }
  const int w = image->width, h = image->height;
  image->Reset(w, h, opt.background);
  depth_.assign(static_cast<size_t>(w) * h, -std::numeric_limits<float>::infinity());

  // Projected positions and (for shading) camera-space area-weighted vertex normals.
  std::vector<std::array<double, 3>> scr(nv), cam(nv);
  for (size_t i = 0; i < nv; ++i) {
    scr[i] = view.Project(xyz + 3 * i);
    cam[i] = view.ToCamera(xyz + 3 * i);
  }
  std::vector<std::array<double, 3>> nrm(nv, {0, 0, 0});
  for (size_t t = 0; t < nt; ++t) {
    const auto& a = cam[tris[3 * t]];
    const auto& b = cam[tris[3 * t + 1]];
    const auto& c = cam[tris[3 * t + 2]];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) nrm[tris[3 * t + k]][d] += n[d];
    }
  }
  const double ll = std::sqrt(double(opt.light_dir[0]) * opt.light_dir[0] +
                              double(opt.light_dir[1]) * opt.light_dir[1] +
                              double(opt.light_dir[2]) * opt.light_dir[2]);
  std::vector<std::array<double, 3>> col(nv);
  for (size_t i = 0; i < nv; ++i) {
    std::array<double, 3> base = {0.8, 0.8, 0.8};
    if (vertex_rgb) base = {vertex_rgb[3 * i], vertex_rgb[3 * i + 1], vertex_rgb[3 * i + 2]};
    double inten = 1.0;
    if (opt.shading) {
      const auto& n = nrm[i];
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const double ndl =
          len > 0 ? (n[0] * opt.light_dir[0] + n[1] * opt.light_dir[1] + n[2] * opt.light_dir[2]) /
                        (len * ll)
                  : 0.0;
      inten = opt.ambient + opt.diffuse * std::fabs(ndl);
    }
    for (int d = 0; d < 3; ++d) col[i][d] = std::min(1.0, base[d] * inten);
  }

  for (size_t t = 0; t < nt; ++t) {
    uint32_t i0 = tris[3 * t], i1 = tris[3 * t + 1], i2 = tris[3 * t + 2];
    // Orient every triangle the same way on screen (both sides are drawn).
    double area = (scr[i1][0] - scr[i0][0]) * (scr[i2][1] - scr[i0][1]) -
                  (scr[i1][1] - scr[i0][1]) * (scr[i2][0] - scr[i0][0]);
    if (area == 0) continue;
    if (area > 0) {
      std::swap(i1, i2);
      area = -area;
    }
    const auto &p0 = scr[i0], &p1 = scr[i1], &p2 = scr[i2];
    const int x_lo = std::max(0, static_cast<int>(std::floor(std::min({p0[0], p1[0], p2[0]}))));
    const int x_hi = std::min(w - 1, static_cast<int>(std::ceil(std::max({p0[0], p1[0], p2[0]}))));
    const int y_lo = std::max(0, static_cast<int>(std::floor(std::min({p0[1], p1[1], p2[1]}))));
    const int y_hi = std::min(h - 1, static_cast<int>(std::ceil(std::max({p0[1], p1[1], p2[1]}))));
    const bool tl0 = TopLeft(p1[0], p1[1], p2[0], p2[1]);
    const bool tl1 = TopLeft(p2[0], p2[1], p0[0], p0[1]);
    const bool tl2 = TopLeft(p0[0], p0[1], p1[0], p1[1]);
    for (int y = y_lo; y <= y_hi; ++y) {
      const double py = y + 0.5;
      for (int x = x_lo; x <= x_hi; ++x) {
        const double px = x + 0.5;
        // Edge functions (negative area orientation: inside means all <= 0).
        const double w0 = (p2[0] - p1[0]) * (py - p1[1]) - (p2[1] - p1[1]) * (px - p1[0]);
        const double w1 = (p0[0] - p2[0]) * (py - p2[1]) - (p0[1] - p2[1]) * (px - p2[0]);
        const double w2 = (p1[0] - p0[0]) * (py - p0[1]) - (p1[1] - p0[1]) * (px - p0[0]);
        if (w0 > 0 || w1 > 0 || w2 > 0) continue;
        if ((w0 == 0 && !tl0) || (w1 == 0 && !tl1) || (w2 == 0 && !tl2)) continue;
        const double b0 = w0 / area, b1 = w1 / area, b2 = w2 / area;
        const double z = b0 * p0[2] + b1 * p1[2] + b2 * p2[2];
        float& zb = depth_[static_cast<size_t>(y) * w + x];
        if (!(z > zb)) continue;
        zb = static_cast<float>(z);
        uint8_t* out = image->At(x, y);
        for (int d = 0; d < 3; ++d) {
          const double v = b0 * col[i0][d] + b1 * col[i1][d] + b2 * col[i2][d];
          out[d] = static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
        }
      }
    }
  }

  if (opt.wireframe) {
    // Edges drawn where they are not hidden: the sampled depth along the edge must be
    // within a small tolerance of the z-buffer.
    const double tol = 1.5 / std::max(view.scale, 1e-9);
    for (size_t t = 0; t < nt; ++t) {
      for (int k = 0; k < 3; ++k) {
        const auto& a = scr[tris[3 * t + k]];
        const auto& b = scr[tris[3 * t + (k + 1) % 3]];
        const int steps = std::max(
            1,
            static_cast<int>(std::ceil(std::max(std::fabs(b[0] - a[0]), std::fabs(b[1] - a[1])))));
        for (int s = 0; s <= steps; ++s) {
          const double f = static_cast<double>(s) / steps;
          const int x = static_cast<int>(std::floor(a[0] + f * (b[0] - a[0])));
          const int y = static_cast<int>(std::floor(a[1] + f * (b[1] - a[1])));
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const double z = a[2] + f * (b[2] - a[2]);
          if (z + tol >= depth_[static_cast<size_t>(y) * w + x])
            Blend(image->At(x, y), opt.wire_color);
        }
      }
    }
  }
  return Status::Ok();
}

void DrawLine2D(double x0, double y0, double x1, double y1, std::array<uint8_t, 3> color,
                RgbImage* image) {
  const int steps =
      std::max(1, static_cast<int>(std::ceil(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0)))));
  for (int s = 0; s <= steps; ++s) {
    const double f = static_cast<double>(s) / steps;
    const int x = static_cast<int>(std::floor(x0 + f * (x1 - x0)));
    const int y = static_cast<int>(std::floor(y0 + f * (y1 - y0)));
    if (x < 0 || y < 0 || x >= image->width || y >= image->height) continue;
    Blend(image->At(x, y), color);
  }
}

void Rasterizer::DrawLine(const float a[3], const float b[3], const View& view,
                          std::array<uint8_t, 3> color, RgbImage* image) const {
  const auto pa = view.Project(a), pb = view.Project(b);
  DrawLine2D(pa[0], pa[1], pb[0], pb[1], color, image);
}

void Rasterizer::DrawDot(const float p[3], double radius_px, const View& view,
                         std::array<uint8_t, 3> color, RgbImage* image) const {
  const auto c = view.Project(p);
  const int r = static_cast<int>(std::ceil(radius_px));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int x = static_cast<int>(std::floor(c[0])) + dx,
                y = static_cast<int>(std::floor(c[1])) + dy;
      if (x < 0 || y < 0 || x >= image->width || y >= image->height) continue;
      if (dx * dx + dy * dy <= radius_px * radius_px) Blend(image->At(x, y), color);
    }
  }
}

}  // namespace myoface::render
