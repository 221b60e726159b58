#include "myoface/render/rig_render.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "myoface/runtime/arena.h"
#include "myoface/runtime/deformer.h"

namespace myoface::render {
namespace {

// Union-find over the triangles: connected components of the mesh.
std::vector<uint32_t> Components(const Rig& rig) {
  std::vector<uint32_t> parent(rig.num_vertices());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  const uint32_t* t = rig.triangles();
  for (uint32_t i = 0; i < rig.num_triangles(); ++i) {
    const uint32_t a = find(t[3 * i]);
    for (int k = 1; k < 3; ++k) {
      const uint32_t b = find(t[3 * i + k]);
      if (a != b) parent[b] = a;
    }
  }
  for (uint32_t v = 0; v < parent.size(); ++v) parent[v] = find(v);
  return parent;
}

bool IsPupil(const RigFeaturePoint& f) {
  return std::strncmp(f.name, "pupil", 5) == 0 || std::strcmp(f.fdp, "3.5") == 0 ||
         std::strcmp(f.fdp, "3.6") == 0;
}

struct Scratch {
  std::vector<unsigned char> buffer;
  Arena arena;
  Deformer deformer;
};

Status Pose(const Rig& rig, const float* c, std::vector<float>* xyz) {
  xyz->assign(static_cast<size_t>(rig.num_vertices()) * 3, 0.0f);
  if (c == nullptr) {
    std::copy(rig.neutral_xyz(), rig.neutral_xyz() + xyz->size(), xyz->begin());
    return Status::Ok();
  }
  std::vector<unsigned char> buffer(Deformer::ArenaBytes(rig));
  Arena arena(buffer.data(), buffer.size());
  Deformer deformer;
  MYOFACE_RETURN_IF_ERROR(deformer.Init(rig, &arena));
  return deformer.Deform(c, xyz->data());
}

// Turns each eyeball (a separate component holding a pupil feature point) about its
// centre: the gaze g = Ry(yaw) Rx(-pitch) (0, 0, 1) = (sin yaw cos pitch, sin pitch,
// cos yaw cos pitch) in model axes. The centre is one radius (half the component's width)
// behind the pupil point, which is the eyeball's front pole at rest.
void TurnEyes(const Rig& rig, double yaw_deg, double pitch_deg, std::vector<float>* xyz) {
  if (yaw_deg == 0.0 && pitch_deg == 0.0) return;
  const uint32_t nv = rig.num_vertices();
  const std::vector<uint32_t> comp = Components(rig);
  const float* x0 = rig.neutral_xyz();
  const double a = yaw_deg * 3.14159265358979 / 180.0, b = -pitch_deg * 3.14159265358979 / 180.0;
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  // Ry(a) * Rx(b), row-major.
  const double R[9] = {ca, sa * sb, sa * cb, 0, cb, -sb, -sa, ca * sb, ca * cb};
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    const RigFeaturePoint& f = rig.feature_point(k);
    if (!IsPupil(f)) continue;
    const uint32_t id = comp[f.vertex];
    float lo = 1e30f, hi = -1e30f;
    uint32_t members = 0;
    for (uint32_t v = 0; v < nv; ++v) {
      if (comp[v] != id) continue;
      lo = std::min(lo, x0[3 * v]);
      hi = std::max(hi, x0[3 * v]);
      ++members;
    }
    if (members * 2 > nv) continue;  // the pupil point is on the face itself: no eyeball
    const float* p = &(*xyz)[3 * f.vertex];
    const double c[3] = {p[0], p[1], p[2] - 0.5 * (hi - lo)};
    for (uint32_t v = 0; v < nv; ++v) {
      if (comp[v] != id) continue;
      float* q = &(*xyz)[3 * v];
      const double d[3] = {q[0] - c[0], q[1] - c[1], q[2] - c[2]};
      for (int r = 0; r < 3; ++r) {
        q[r] =
            static_cast<float>(c[r] + R[3 * r] * d[0] + R[3 * r + 1] * d[1] + R[3 * r + 2] * d[2]);
      }
    }
  }
}

}  // namespace

std::vector<float> RigVertexColors(const Rig& rig) {
  const uint32_t nv = rig.num_vertices();
  const std::vector<uint32_t> comp = Components(rig);
  std::vector<uint32_t> count(nv, 0);
  for (uint32_t v = 0; v < nv; ++v) ++count[comp[v]];
  const uint32_t largest =
      static_cast<uint32_t>(std::max_element(count.begin(), count.end()) - count.begin());
  std::vector<float> rgb(static_cast<size_t>(nv) * 3);
  const float skin[3] = {0.88f, 0.72f, 0.62f}, inside[3] = {0.35f, 0.08f, 0.08f};
  const float sclera[3] = {0.96f, 0.96f, 0.94f}, iris[3] = {0.30f, 0.20f, 0.12f};
  const float pupil[3] = {0.05f, 0.05f, 0.05f};
  for (uint32_t v = 0; v < nv; ++v) {
    const float* c = comp[v] == largest ? skin : inside;
    std::copy(c, c + 3, &rgb[3 * v]);
  }
  const float* x = rig.neutral_xyz();
  // Lips: skin inside the outer-lip contour (iBUG 48-59, frontal projection) is tinted.
  std::vector<int> lip(12, -1);
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    const int ib = rig.feature_point(k).ibug;
    if (ib >= 48 && ib <= 59) lip[ib - 48] = static_cast<int>(rig.feature_point(k).vertex);
  }
  if (std::find(lip.begin(), lip.end(), -1) == lip.end()) {
    const float lip_rgb[3] = {0.78f, 0.45f, 0.45f};
    for (uint32_t v = 0; v < nv; ++v) {
      if (comp[v] != largest) continue;
      // Even-odd point-in-polygon test in (x, y).
      bool in = false;
      const float px = x[3 * v], py = x[3 * v + 1];
      for (int i = 0, j = 11; i < 12; j = i++) {
        const float xi = x[3 * lip[i]], yi = x[3 * lip[i] + 1];
        const float xj = x[3 * lip[j]], yj = x[3 * lip[j] + 1];
        if ((yi > py) != (yj > py) && px < (xj - xi) * (py - yi) / (yj - yi) + xi) in = !in;
      }
      if (in) std::copy(lip_rgb, lip_rgb + 3, &rgb[3 * v]);
    }
  }
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    const RigFeaturePoint& f = rig.feature_point(k);
    if (!IsPupil(f) || comp[f.vertex] == largest) continue;
    const uint32_t id = comp[f.vertex];
    // Eyeball radius from the component's extent; iris ~45% of it, pupil ~18%.
    float lo = 1e30f, hi = -1e30f;
    for (uint32_t v = 0; v < nv; ++v) {
      if (comp[v] != id) continue;
      lo = std::min(lo, x[3 * v]);
      hi = std::max(hi, x[3 * v]);
    }
    const float r = 0.5f * (hi - lo);
    const float* p = x + 3 * f.vertex;
    for (uint32_t v = 0; v < nv; ++v) {
      if (comp[v] != id) continue;
      const float d = std::sqrt((x[3 * v] - p[0]) * (x[3 * v] - p[0]) +
                                (x[3 * v + 1] - p[1]) * (x[3 * v + 1] - p[1]) +
                                (x[3 * v + 2] - p[2]) * (x[3 * v + 2] - p[2]));
      const float* c = d < 0.2f * r ? pupil : (d < 0.5f * r ? iris : sclera);
      std::copy(c, c + 3, &rgb[3 * v]);
    }
  }
  return rgb;
}

Status RenderRig(const Rig& rig, const float* c, const RigRenderOptions& opt, RgbImage* out) {
  if (opt.width <= 0 || opt.height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "render: image size %dx%d", opt.width,
                         opt.height);
  }
  std::vector<float> xyz;
  MYOFACE_RETURN_IF_ERROR(Pose(rig, c, &xyz));
  TurnEyes(rig, opt.gaze_yaw_deg, opt.gaze_pitch_deg, &xyz);
  const View view = FitView(rig.neutral_xyz(), rig.num_vertices(), opt.width, opt.height,
                            opt.yaw_deg, opt.pitch_deg, opt.fill);
  const std::vector<float> colors = RigVertexColors(rig);
  ShadeOptions shade;
  shade.wireframe = opt.wireframe;
  shade.light_dir = {-0.3f, 0.35f, 1.0f};
  out->Reset(opt.width, opt.height, shade.background);
  Rasterizer raster;
  MYOFACE_RETURN_IF_ERROR(raster.DrawMesh(xyz.data(), rig.num_vertices(), rig.triangles(),
                                          rig.num_triangles(), colors.data(), view, shade, out));
  if (opt.muscles) {
    for (int i = 0; i < rig.num_muscles(); ++i) {
      const MuscleParams& m = rig.muscle(i).params;
      switch (m.kind) {
        case MuscleKind::kLinear:
        case MuscleKind::kGeoface:
        case MuscleKind::kRadial:
          raster.DrawLine(m.attachment, m.insertion, view, {200, 20, 20}, out);
          raster.DrawDot(m.insertion, 2.0, view, {200, 20, 20}, out);
          raster.DrawDot(m.attachment, 1.5, view, {90, 0, 0}, out);
          break;
        case MuscleKind::kSphincter: {
          // Ellipse in the muscle's plane: u = axis_x (made perpendicular), v = n x u.
          const float* n = m.normal;
          const float nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
          const float nn[3] = {n[0] / nl, n[1] / nl, n[2] / nl};
          const float an = m.axis_x[0] * nn[0] + m.axis_x[1] * nn[1] + m.axis_x[2] * nn[2];
          float u[3] = {m.axis_x[0] - an * nn[0], m.axis_x[1] - an * nn[1],
                        m.axis_x[2] - an * nn[2]};
          const float ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
          for (float& e : u) e /= ul;
          const float v[3] = {nn[1] * u[2] - nn[2] * u[1], nn[2] * u[0] - nn[0] * u[2],
                              nn[0] * u[1] - nn[1] * u[0]};
          for (int s = 0; s < 48; ++s) {
            float p[2][3];
            for (int k = 0; k < 2; ++k) {
              const double a = 2 * 3.14159265358979 * (s + k) / 48;
              for (int d = 0; d < 3; ++d) {
                p[k][d] = static_cast<float>(m.center[d] + m.semi_a * std::cos(a) * u[d] +
                                             m.semi_b * std::sin(a) * v[d]);
              }
            }
            raster.DrawLine(p[0], p[1], view, {20, 60, 200}, out);
          }
          break;
        }
        case MuscleKind::kRotation:
          raster.DrawDot(m.pivot, 3.0, view, {230, 130, 0}, out);
          break;
      }
    }
  }
  if (opt.feature_points) {
    for (int k = 0; k < rig.num_feature_points(); ++k) {
      const RigFeaturePoint& f = rig.feature_point(k);
      raster.DrawDot(
          &xyz[3 * f.vertex], 2.0, view,
          f.rigid ? std::array<uint8_t, 3>{30, 60, 230} : std::array<uint8_t, 3>{20, 170, 40}, out);
    }
  }
  return Status::Ok();
}

Status RenderContactSheet(const Rig& rig, const std::vector<std::string>& names, int columns,
                          int tile, const RigRenderOptions& opt, RgbImage* out) {
  if (names.empty() || columns <= 0 || tile < 32) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "contact sheet: %zu names, %d columns, tile %d px", names.size(), columns,
                         tile);
  }
  // Everything is checked before the sheet is allocated: every name, and the sheet's size
  // (`--expressions` with thousands of names allocated gigabytes first).
  for (const std::string& name : names) {
    if (rig.FindExpression(name.c_str()) < 0) {
      return Status::Error(StatusCode::kNotFound, "contact sheet: rig %s has no expression %s",
                           rig.name(), name.c_str());
    }
  }
  const int64_t rows = (static_cast<int64_t>(names.size()) + columns - 1) / columns;
  const int label = std::max(12, tile / 14), scale = std::max(1, label / 9);
  const int64_t sheet_w = static_cast<int64_t>(columns) * tile;
  const int64_t sheet_h = rows * (tile + label);
  if (sheet_w * sheet_h > kMaxContactSheetPixels) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "contact sheet: %zu tiles of %d px make %lldx%lld pixels, more than %lld",
                         names.size(), tile, static_cast<long long>(sheet_w),
                         static_cast<long long>(sheet_h),
                         static_cast<long long>(kMaxContactSheetPixels));
  }
  out->Reset(static_cast<int>(sheet_w), static_cast<int>(sheet_h), {255, 255, 255});
  RigRenderOptions o = opt;
  o.width = o.height = tile;
  for (size_t i = 0; i < names.size(); ++i) {
    const int e = rig.FindExpression(names[i].c_str());
    if (e < 0) {
      return Status::Error(StatusCode::kNotFound, "contact sheet: rig %s has no expression %s",
                           rig.name(), names[i].c_str());
    }
    RgbImage img;
    MYOFACE_RETURN_IF_ERROR(RenderRig(rig, rig.expression_contractions(e), o, &img));
    const int x0 = static_cast<int>(i % columns) * tile;
    const int y0 = static_cast<int>(i / columns) * (tile + label);
    for (int y = 0; y < tile; ++y) {
      std::memcpy(out->At(x0, y0 + y), img.At(0, y), static_cast<size_t>(tile) * 3);
    }
    const int text_w = static_cast<int>(names[i].size()) * 6 * scale;
    DrawText(names[i], x0 + (tile - text_w) / 2, y0 + tile + (label - 7 * scale) / 2, scale,
             {20, 20, 20}, out);
  }
  return Status::Ok();
}

}  // namespace myoface::render
