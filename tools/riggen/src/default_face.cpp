// The default face generator: samples FaceShape on a grid wrapped around the head,
// opens slits for the eyes and the mouth (duplicated vertices along the lid and lip
// contact lines), adds eyeballs and a mouth cavity, then defines vertex groups, muscles,
// feature points and expressions on that mesh. Everything is computed on |x| and
// mirrored, so left and right are exact mirror images (same vertex order per side).
#include "myoface/riggen/default_face.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>

#include "face_shape.h"
#include "myoface/core/math_constants.h"
#include "myoface/rigc/rig_json.h"

namespace myoface::riggen {
namespace {

// Coordinates are stored rounded to 1 micrometre so the files stay readable; adding 0.0
// turns -0 into +0.
double Round3(double v) { return std::round(v * 1000.0) / 1000.0 + 0.0; }
float F3(double v) { return static_cast<float>(Round3(v)); }
Vec3f V3(double x, double y, double z) { return {F3(x), F3(y), F3(z)}; }

struct P3 {
  double x, y, z;
};

class Builder {
 public:
  Builder(const DefaultFaceParams& p, RigSource* out) : p_(p), shape_(p), rig_(*out) {}

  void Build();

 private:
  // --- mesh ---
  void MakeColumnsAndRows();
  double RowY(int r, double abs_theta) const;
  void MakeSlits();
  void MakeGrid();
  void MakeEyeballs();
  void MakeCavity();
  void MakeTriangles();
  int GridVertex(int r, int j) const { return r * nc_ + j; }
  int Mirror(int j) const { return nc_ - 1 - j; }
  // Vertex used by a triangle at (r, j): above = the triangle lies above row r.
  int CellVertex(int r, int j, bool above) const {
    const int v = GridVertex(r, j);
    return above && dup_[v] >= 0 ? dup_[v] : v;
  }
  // --- rig ---
  void MakeGroups();
  void MakeMuscles();
  void MakeFeaturePoints();
  void MakeExpressions();
  int AddGroup(const std::string& name, const std::map<uint32_t, double>& members);
  P3 Pos(int v) const {
    const Vec3f& q = rig_.vertices[v];
    return {q[0], q[1], q[2]};
  }
  int NearestGrid(double x, double y, int row_lo, int row_hi) const;
  int InteriorColumnNear(const std::vector<int>& cols, double ax) const;

  const DefaultFaceParams& p_;
  FaceShape shape_;
  RigSource& rig_;

  int nc_ = 0, nr_ = 0, mid_ = 0;
  int row_mouth_ = 0, row_eye_ = 0;
  std::vector<double> theta_;     // per column
  std::vector<double> y0_;        // per grid vertex: height before the slits open
  std::vector<int> dup_;          // per grid vertex: upper-edge duplicate or -1
  std::vector<char> upper_side_;  // per vertex: 1 if on the upper side of a slit (dups)
  // Slits on the subject's left (x > 0); the right side uses Mirror(col).
  int eye_inner_ = -1, eye_outer_ = -1;  // corner columns (x > 0)
  std::vector<int> eye_cols_;            // interior columns (x > 0), by ascending x
  std::vector<double> eye_prof_;         // opening profile per interior column
  int mouth_corner_ = -1;                // corner column (x > 0)
  std::vector<int> mouth_cols_;          // interior columns, all of them, ascending x
  std::vector<double> mouth_prof_;
  int eyeball_first_[2] = {0, 0};  // first vertex of the left / right eyeball
  int eyeball_count_ = 0;
  int cavity_first_ = 0, cavity_count_ = 0;
  double blink_degrees_ = 0;
  std::map<uint32_t, double> upper_lid_[2], lower_lid_[2];       // [0] left (x>0), [1] right
  std::map<std::string, std::map<uint32_t, double>> exclusion_;  // vertex sets muscles skip
};

// ---------------------------------------------------------------------------------------
// Mesh

void Builder::MakeColumnsAndRows() {
  nc_ = p_.columns;
  mid_ = (nc_ - 1) / 2;
  theta_.resize(nc_);
  for (int j = 0; j < nc_; ++j) {
    // Denser in the middle of the face, where the features are.
    const double s = static_cast<double>(j - mid_) / mid_;
    theta_[j] = p_.side_angle_deg * kDegToRad * (0.6 * s + 0.4 * s * s * s);
  }
  row_mouth_ = p_.rows_chin_to_mouth;
  row_eye_ = row_mouth_ + p_.rows_mouth_to_eye;
  nr_ = row_eye_ + p_.rows_eye_to_top + 1;
}

double Builder::RowY(int r, double abs_theta) const {
  if (r <= row_mouth_) {
    // The lower edge follows the jaw line: the chin at the front, the jaw angle at the side.
    const double c = std::min(1.0, 1.0 - std::cos(abs_theta));
    const double bottom = p_.chin_y + (p_.gonion_y - p_.chin_y) * std::pow(c, 0.7);
    const double s = static_cast<double>(r) / row_mouth_;
    return p_.mouth_y + (bottom - p_.mouth_y) * (1.0 - s);
  }
  if (r <= row_eye_) {
    const double s = static_cast<double>(r - row_mouth_) / (row_eye_ - row_mouth_);
    return p_.mouth_y + (p_.eye_y - p_.mouth_y) * s;
  }
  const double s = static_cast<double>(r - row_eye_) / (nr_ - 1 - row_eye_);
  const double a = 0.63;  // first spacing ~2.5 mm, growing towards the hairline
  return p_.eye_y + (p_.top_y - p_.eye_y) * (a * s + (1 - a) * s * s);
}

void Builder::MakeSlits() {
  // Eye: columns whose x on the fissure line lies within the fissure.
  std::vector<int> span;
  for (int j = mid_ + 1; j < nc_; ++j) {
    const double ax = shape_.HalfWidth(p_.eye_y) * std::sin(theta_[j]);
    if (std::fabs(ax - p_.eye_x) <= p_.eye_half_width) span.push_back(j);
  }
  eye_inner_ = span.front();
  eye_outer_ = span.back();
  eye_cols_.assign(span.begin() + 1, span.end() - 1);
  const double ax0 = shape_.HalfWidth(p_.eye_y) * std::sin(theta_[eye_inner_]);
  const double ax1 = shape_.HalfWidth(p_.eye_y) * std::sin(theta_[eye_outer_]);
  for (int j : eye_cols_) {
    const double ax = shape_.HalfWidth(p_.eye_y) * std::sin(theta_[j]);
    eye_prof_.push_back(std::pow(std::sin(kPi * (ax - ax0) / (ax1 - ax0)), 0.7));
  }
  // Mouth: symmetric about the midline.
  int corner = mid_;
  for (int j = mid_; j < nc_; ++j) {
    const double ax = shape_.HalfWidth(p_.mouth_y) * std::sin(theta_[j]);
    if (ax <= p_.mouth_half_width) corner = j;
  }
  mouth_corner_ = corner;
  const double axc = shape_.HalfWidth(p_.mouth_y) * std::sin(theta_[corner]);
  for (int j = Mirror(corner) + 1; j < corner; ++j) {
    mouth_cols_.push_back(j);
    const double ax = shape_.HalfWidth(p_.mouth_y) * std::sin(std::fabs(theta_[j]));
    mouth_prof_.push_back(std::sqrt(std::max(0.0, 1.0 - (ax / axc) * (ax / axc))));
  }
}

void Builder::MakeGrid() {
  const int n = nr_ * nc_;
  y0_.assign(n, 0);
  dup_.assign(n, -1);
  // Per-column opening profile of each slit (0 outside).
  std::vector<double> eye_prof(nc_, 0), mouth_prof(nc_, 0);
  std::vector<char> eye_col(nc_, 0), mouth_col(nc_, 0);
  for (size_t k = 0; k < eye_cols_.size(); ++k) {
    eye_prof[eye_cols_[k]] = eye_prof[Mirror(eye_cols_[k])] = eye_prof_[k];
    eye_col[eye_cols_[k]] = eye_col[Mirror(eye_cols_[k])] = 1;
  }
  for (size_t k = 0; k < mouth_cols_.size(); ++k) {
    mouth_prof[mouth_cols_[k]] = mouth_prof_[k];
    mouth_col[mouth_cols_[k]] = 1;
  }
  const double ru = p_.upper_lid_open + 6.0, rl = p_.lower_lid_open + 5.0;  // lid reach
  const double rm = 5.0;                                                    // lip reach
  // `slit`: 0 = a grid vertex, 1 = an eye-slit duplicate, 2 = a mouth-slit duplicate.
  auto place = [&](int r, int j, int slit) {
    const double at = std::fabs(theta_[j]);
    const double y0 = RowY(r, at);
    const double ax = shape_.HalfWidth(y0) * std::sin(at);
    double dy = 0;
    // Open the eye: the upper side moves up, the lower down, fading with distance
    // (linearly, so rows never cross: the reach exceeds the opening).
    if (eye_col[j]) {
      const double d = y0 - p_.eye_y;
      if (d > 0 || (d == 0 && slit == 1)) {
        dy += p_.upper_lid_open * eye_prof[j] * std::max(0.0, 1 - d / ru);
      } else {
        dy -= p_.lower_lid_open * eye_prof[j] * std::max(0.0, 1 + d / rl);
      }
    }
    if (mouth_col[j]) {
      const double d = y0 - p_.mouth_y;
      if (d > 0 || (d == 0 && slit == 2)) {
        dy += p_.lip_gap * mouth_prof[j] * std::max(0.0, 1 - d / rm);
      } else {
        dy -= p_.lip_gap * mouth_prof[j] * std::max(0.0, 1 + d / rm);
      }
    }
    const double y = y0 + dy;
    double z = shape_.SurfaceZ(ax, y, at);
    if (r <= row_mouth_) {  // the lower edge turns under the chin
      const double s = static_cast<double>(r) / row_mouth_;
      const double u = std::max(0.0, 1.0 - s / 0.35);
      z -= 16.0 * u * u;
    }
    const double x = theta_[j] < 0 ? -ax : (theta_[j] > 0 ? ax : 0.0);
    rig_.vertices.push_back(V3(x, y, z));
    return y0;
  };
  for (int r = 0; r < nr_; ++r) {
    for (int j = 0; j < nc_; ++j) y0_[GridVertex(r, j)] = place(r, j, 0);
  }
  upper_side_.assign(rig_.vertices.size(), 0);
  // Upper-edge duplicates along the eye and mouth slits.
  auto add_dups = [&](int r, const std::vector<int>& cols, int slit) {
    for (int j : cols) {
      dup_[GridVertex(r, j)] = static_cast<int>(rig_.vertices.size());
      place(r, j, slit);
      upper_side_.push_back(1);
    }
  };
  std::vector<int> eye_both;
  for (int j : eye_cols_) eye_both.push_back(Mirror(j));
  std::sort(eye_both.begin(), eye_both.end());
  for (int j : eye_cols_) eye_both.push_back(j);
  add_dups(row_eye_, eye_both, 1);
  add_dups(row_mouth_, mouth_cols_, 2);
}

void Builder::MakeEyeballs() {
  const int rings = p_.eyeball_rings, segs = p_.eyeball_segments;
  eyeball_count_ = 2 + (rings - 1) * segs;
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    eyeball_first_[side] = static_cast<int>(rig_.vertices.size());
    const double cx = shape_.eye_cx(), cy = shape_.eye_cy(), cz = shape_.eye_cz();
    const double rb = p_.eyeball_radius;
    rig_.vertices.push_back(V3(sx * cx, cy, cz + rb));  // front pole = pupil centre
    for (int k = 1; k < rings; ++k) {
      const double rho = kPi * k / rings;
      for (int s = 0; s < segs; ++s) {
        const double phi = 2 * kPi * s / segs;
        rig_.vertices.push_back(V3(sx * (cx + rb * std::sin(rho) * std::cos(phi)),
                                   cy + rb * std::sin(rho) * std::sin(phi),
                                   cz + rb * std::cos(rho)));
      }
    }
    rig_.vertices.push_back(V3(sx * cx, cy, cz - rb));
    const int b = eyeball_first_[side];
    auto ring = [&](int k, int s) { return b + 1 + (k - 1) * segs + (s % segs); };
    std::vector<std::array<uint32_t, 3>> tris;
    for (int s = 0; s < segs; ++s) {
      tris.push_back({uint32_t(b), uint32_t(ring(1, s)), uint32_t(ring(1, s + 1))});
      for (int k = 1; k + 1 < rings; ++k) {
        tris.push_back(
            {uint32_t(ring(k, s)), uint32_t(ring(k + 1, s)), uint32_t(ring(k + 1, s + 1))});
        tris.push_back(
            {uint32_t(ring(k, s)), uint32_t(ring(k + 1, s + 1)), uint32_t(ring(k, s + 1))});
      }
      tris.push_back({uint32_t(ring(rings - 1, s)), uint32_t(b + eyeball_count_ - 1),
                      uint32_t(ring(rings - 1, s + 1))});
    }
    // Outward winding on the left eye; the mirror image reverses it.
    for (auto t : tris) {
      if (side == 1) std::swap(t[1], t[2]);
      rig_.triangles.push_back(t);
    }
  }
}

void Builder::MakeCavity() {
  // A dark wall behind the lips that the open mouth reveals.
  const int cols = 9, rows = 7;
  cavity_first_ = static_cast<int>(rig_.vertices.size());
  cavity_count_ = cols * rows;
  const double z0 = shape_.FrontZ(0, p_.mouth_y) - 20.0;
  for (int r = 0; r < rows; ++r) {
    const double y = p_.mouth_y - 28.0 + 42.0 * r / (rows - 1);
    for (int c = 0; c < cols; ++c) {
      const double x = 24.0 * (c - 4) / 4.0;
      rig_.vertices.push_back(V3(x, y, z0 - 0.02 * x * x));
    }
  }
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const uint32_t a = cavity_first_ + r * cols + c, b = a + 1, d = a + cols, e = d + 1;
      if (c < 4) {
        rig_.triangles.push_back({a, b, e});
        rig_.triangles.push_back({a, e, d});
      } else {
        rig_.triangles.push_back({a, b, d});
        rig_.triangles.push_back({b, e, d});
      }
    }
  }
}

void Builder::MakeTriangles() {
  // Counter-clockwise seen from the front; the diagonal is mirrored between the halves.
  for (int r = 0; r + 1 < nr_; ++r) {
    for (int j = 0; j + 1 < nc_; ++j) {
      const uint32_t a = CellVertex(r, j, true), b = CellVertex(r, j + 1, true);
      const uint32_t c = CellVertex(r + 1, j + 1, false), d = CellVertex(r + 1, j, false);
      if (j < mid_) {
        rig_.triangles.push_back({a, b, c});
        rig_.triangles.push_back({a, c, d});
      } else {
        rig_.triangles.push_back({a, b, d});
        rig_.triangles.push_back({b, c, d});
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Vertex groups

int Builder::AddGroup(const std::string& name, const std::map<uint32_t, double>& members) {
  VertexGroupSource g;
  g.name = name;
  for (const auto& [v, w] : members) {
    const float wr = F3(std::min(1.0, w));
    if (wr > 0.0f) g.members.emplace_back(v, wr);
  }
  rig_.groups.push_back(std::move(g));
  return static_cast<int>(rig_.groups.size()) - 1;
}

void Builder::MakeGroups() {
  std::map<uint32_t, double> fixed;
  for (int side = 0; side < 2; ++side) {
    for (int k = 0; k < eyeball_count_; ++k) fixed[eyeball_first_[side] + k] = 1.0;
  }
  for (int k = 0; k < cavity_count_; ++k) fixed[cavity_first_ + k] = 1.0;
  AddGroup("eyes_and_cavity", fixed);

  // Jaw: the lower lip, chin and jaw move with the mandible; the upper lip does not.
  // Lateral to the mouth corners the weight blends smoothly into the cheek.
  std::map<uint32_t, double> jaw;
  const double axc = shape_.HalfWidth(p_.mouth_y) * std::sin(theta_[mouth_corner_]);
  const int nv_grid = nr_ * nc_;
  for (int v = 0; v < static_cast<int>(upper_side_.size()); ++v) {
    const bool dup = v >= nv_grid;
    int r = 0, j = 0;
    if (!dup) {
      r = v / nc_;
      j = v % nc_;
    } else {
      for (int g = 0; g < nv_grid; ++g) {
        if (dup_[g] == v) {
          r = g / nc_;
          j = g % nc_;
          break;
        }
      }
    }
    const double y0 = y0_[GridVertex(r, j)];
    const P3 q = Pos(v);
    const double ax = std::fabs(q.x);
    const double at = std::fabs(theta_[j]);
    const bool in_slit = std::find(mouth_cols_.begin(), mouth_cols_.end(), j) != mouth_cols_.end();
    double w_mid;
    if (r == row_mouth_ && in_slit) {
      w_mid = dup ? 0.0 : 1.0;
    } else if (ax < axc && r != row_mouth_) {
      w_mid = y0 < p_.mouth_y ? 1.0 : 0.0;
    } else {
      w_mid = 0.5 + 0.5 * std::clamp(-(y0 - p_.mouth_y) / 6.0, -1.0, 1.0);
    }
    const double w_cheek = 1.0 - SmoothStep(-48.0, -8.0, y0);
    const double m = 1.0 - SmoothStep(14.0, 38.0, ax);
    double w = (m * w_mid + (1 - m) * w_cheek) * (1.0 - SmoothStep(55.0, 85.0, at / kDegToRad));
    if (y0 > p_.mouth_y + 25.0) w = 0;
    if (w > 0) jaw[v] = w;
  }
  // The lower half of the mouth cavity goes with the jaw, so it stays behind the chin.
  for (int k = 0; k < cavity_count_; ++k) {
    const double y = rig_.vertices[cavity_first_ + k][1];
    const double w = std::clamp((p_.mouth_y - y) / 20.0, 0.0, 1.0);
    if (w > 0) jaw[cavity_first_ + k] = w;
  }
  AddGroup("jaw", jaw);

  // Eyelids. The upper lid rotates about the eye's x axis; each column's margin weight
  // is the angle that brings it onto the lower margin, over the largest such angle
  // (the blink muscle's degrees per unit), so blink = 1 closes the eye exactly.
  const double cy = shape_.eye_cy(), cz = shape_.eye_cz();
  auto angle = [&](int v) {
    const P3 q = Pos(v);
    return std::atan2(q.y - cy, q.z - cz) / kDegToRad;
  };
  std::vector<double> needed;
  for (int j : eye_cols_) {
    const int lo = GridVertex(row_eye_, j), up = dup_[lo];
    needed.push_back(angle(up) - angle(lo));
  }
  blink_degrees_ = std::ceil(*std::max_element(needed.begin(), needed.end()) * 100.0) / 100.0;
  for (int side = 0; side < 2; ++side) {
    for (size_t k = 0; k < eye_cols_.size(); ++k) {
      const int j = side == 0 ? eye_cols_[k] : Mirror(eye_cols_[k]);
      const double wm = needed[k] / blink_degrees_;
      for (int r = row_eye_; r < nr_; ++r) {
        const int g = GridVertex(r, j);
        const double d = y0_[g] - p_.eye_y;
        const double decay = d <= 8.0 ? 1.0 : std::max(0.0, 1.0 - (d - 8.0) / 6.0);
        if (decay <= 0) break;
        upper_lid_[side][r == row_eye_ ? dup_[g] : g] = wm * decay;
      }
      for (int r = row_eye_; r >= 0; --r) {
        const int g = GridVertex(r, j);
        const double d = p_.eye_y - y0_[g];
        const double decay = d <= 5.0 ? 1.0 : std::max(0.0, 1.0 - (d - 5.0) / 6.0);
        if (decay <= 0) break;
        lower_lid_[side][g] = eye_prof_[k] * decay;
      }
    }
  }
  AddGroup("upper_lid_L", upper_lid_[0]);
  AddGroup("upper_lid_R", upper_lid_[1]);
  AddGroup("lower_lid_L", lower_lid_[0]);
  AddGroup("lower_lid_R", lower_lid_[1]);
  for (int side = 0; side < 2; ++side) {
    std::map<uint32_t, double>& g =
        exclusion_[side == 0 ? "fixed_and_upper_lid_L" : "fixed_and_upper_lid_R"];
    g = fixed;
    for (const auto& [v, w] : upper_lid_[side]) g[v] = 1.0;
    // The eye corners are rigid feature points (pose anchors): keep them still.
    const int inner = side == 0 ? eye_inner_ : Mirror(eye_inner_);
    const int outer = side == 0 ? eye_outer_ : Mirror(eye_outer_);
    g[GridVertex(row_eye_, inner)] = g[GridVertex(row_eye_, outer)] = 1.0;
  }
  exclusion_["eyes_and_cavity"] = fixed;
  // Lip zones, for muscles that act on one lip only.
  std::map<uint32_t, double> lower = fixed, upper = fixed;
  for (int r = 0; r < nr_; ++r) {
    for (int j = 0; j < nc_; ++j) {
      const int g = GridVertex(r, j);
      const double ax = std::fabs(rig_.vertices[g][0]);
      if (ax > axc + 8.0) continue;
      const bool slit = dup_[g] >= 0 && r == row_mouth_;
      if ((y0_[g] < p_.mouth_y && y0_[g] > p_.mouth_y - 30.0) || slit) lower[g] = 1.0;
      if (y0_[g] > p_.mouth_y && y0_[g] < p_.mouth_y + 20.0) upper[g] = 1.0;
      if (slit) upper[dup_[g]] = 1.0;
    }
  }
  exclusion_["fixed_and_lower_lip"] = lower;
  exclusion_["fixed_and_upper_lip"] = upper;
}

// ---------------------------------------------------------------------------------------
// Muscles

// The AU6 eye sphincter: semi-axes of its ellipse about the eye centre (x along the
// fissure, y up), how far its centre sits above the fissure line, the tilt of its plane
// and the heights over which it fades out below the brows.
constexpr double kEyeSphincterA = 30.0;
constexpr double kEyeSphincterB = 26.0;
constexpr double kEyeSphincterRise = 6.0;
constexpr double kEyeSphincterTiltDeg = 45.0;  // plane normal tilted down from +z
constexpr double kEyeSphincterBrowFade0 = 52.0;
constexpr double kEyeSphincterBrowFade1 = 59.0;

struct LinearSpec {
  const char* name;
  int au;
  double a_x, a_y, a_depth;  // attachment: frontal point (|x|, y), this far under the skin
  double i_x, i_y;           // insertion: on the skin
  double zone_deg, reach;    // fall_start = |V2 - V1|, fall_end = fall_start + reach
  double hi;                 // range [0, hi]
  const char* group;         // exclusion group ("L" suffix replaced per side) or ""
};

void Builder::MakeMuscles() {
  // Linear muscles of the subject's left side (x > 0); the right side is the mirror.
  // Contraction unit: 1 = at most 1 mm of skin travel (the linear kernel's scale).
  const LinearSpec specs[] = {
      {"frontalis_medial", 1, 16, 104, 4, 20, 56, 30, 8, 8, "eyes_and_cavity"},
      {"frontalis_lateral", 2, 40, 100, 4, 44, 56, 30, 8, 8, "eyes_and_cavity"},
      {"corrugator", 4, 6, 42, 6, 28, 58, 30, 10, 10, "eyes_and_cavity"},
      // AU6 is the eye sphincter below (not a linear muscle); this row keeps its place.
      {"orbicularis_oculi_orbital", 6, 0, 0, 0, 0, 0, 0, 0, 0.5, ""},
      {"levator_labii_superioris_alaeque_nasi", 9, 10, 44, 3, 15, 2, 18, 14, 8,
       "fixed_and_lower_lip"},
      {"levator_labii_superioris", 10, 24, 26, 5, 12, -15, 20, 8, 6, "fixed_and_lower_lip"},
      {"zygomatic_major", 12, 58, 22, 10, 25, -22, 20, 10, 10, "eyes_and_cavity"},
      // Buccinator and risorius attach just under the cheek skin (at the molars / over the
      // masseter): from deep behind the face their pull was mostly along z, which a
      // frontal camera barely sees. Buccinator moves the corner points only; risorius
      // also stretches the lips (its reach) and pulls a little down.
      {"buccinator", 14, 46, -21, 6, 25, -22, 16, 4, 8, "eyes_and_cavity"},
      {"depressor_anguli_oris", 15, 33, -62, 4, 25, -23, 20, 8, 7, "eyes_and_cavity"},
      // DLI comes from the mandible lateral to the chin, so it pulls the lower lip down and
      // out, which the jaw and mentalis (straight down / up) do not.
      {"depressor_labii_inferioris", 16, 22, -60, 4, 9, -30, 25, 8, 6, "fixed_and_upper_lip"},
      {"risorius", 20, 54, -34, 5, 25, -22, 30, 18, 10, "eyes_and_cavity"},
  };
  const double my = p_.mouth_y;
  auto frontal = [&](double ax, double y, double depth) {
    return P3{ax, y, shape_.FrontZ(ax, y) - depth};
  };
  auto linear = [&](const LinearSpec& s, double sx, const std::string& suffix,
                    const std::string& twin) {
    MuscleSource m;
    m.name = std::string(s.name) + suffix;
    m.kind = MuscleKind::kLinear;
    const P3 a = frontal(s.a_x, s.a_y, s.a_depth);
    const P3 i = frontal(s.i_x, s.i_y, 0);
    m.attachment = V3(sx * a.x, a.y, a.z);
    m.insertion = V3(sx * i.x, i.y, i.z);
    const double len = std::sqrt((a.x - i.x) * (a.x - i.x) + (a.y - i.y) * (a.y - i.y) +
                                 (a.z - i.z) * (a.z - i.z));
    m.zone_deg = F3(s.zone_deg);
    m.fall_start = F3(len);
    m.fall_end = F3(len + s.reach);
    m.range_lo = 0;
    m.range_hi = F3(s.hi);
    m.action_units = {s.au};
    m.mirror_of = twin;
    std::string g = s.group;
    if (!g.empty() && g.back() == '_') g += suffix.substr(1);
    // The Waters kernel drops from cos(Omega) to 0 at the zone edge; a weight group that
    // tapers to 0 before the edge (and is 0 on the vertices this muscle must not move)
    // keeps the skin smooth.
    const auto& skip = exclusion_.at(g);
    std::map<uint32_t, double> mask;
    const double ox = m.insertion[0] - m.attachment[0], oy = m.insertion[1] - m.attachment[1],
                 oz = m.insertion[2] - m.attachment[2];
    const double ol = std::sqrt(ox * ox + oy * oy + oz * oz);
    for (uint32_t v = 0; v < rig_.vertices.size(); ++v) {
      if (skip.count(v)) continue;
      const Vec3f& q = rig_.vertices[v];
      const double px = q[0] - m.attachment[0], py = q[1] - m.attachment[1],
                   pz = q[2] - m.attachment[2];
      const double d = std::sqrt(px * px + py * py + pz * pz);
      if (!(d > 0) || d > m.fall_end) continue;
      const double mu =
          std::acos(std::clamp((px * ox + py * oy + pz * oz) / (d * ol), -1.0, 1.0)) / kDegToRad;
      const double w = 1.0 - SmoothStep(0.45 * s.zone_deg, 0.95 * s.zone_deg, mu);
      if (w > 0) mask[v] = w;
    }
    m.group = m.name + "_zone";
    m.group_mode = GroupMode::kWeight;
    AddGroup(m.group, mask);
    return m;
  };
  auto rotation = [&](const std::string& name, std::vector<int> aus, P3 pivot, double deg,
                      const std::string& group, float lo, float hi, const std::string& twin) {
    MuscleSource m;
    m.name = name;
    m.kind = MuscleKind::kRotation;
    m.pivot = V3(pivot.x, pivot.y, pivot.z);
    m.axis = {1.0f, 0.0f, 0.0f};
    m.degrees_per_unit = F3(deg);
    m.group = group;
    m.group_mode = GroupMode::kWeight;
    m.range_lo = lo;
    m.range_hi = hi;
    m.action_units = std::move(aus);
    m.mirror_of = twin;
    return m;
  };
  const double cx = shape_.eye_cx(), cy = shape_.eye_cy(), cz = shape_.eye_cz();
  // Orbicularis oculi, orbital part (AU6): a sphincter around each eye. It draws the skin
  // towards the eye from the cheek and the temple: the cheek and the lower lid go up, the
  // lower lid is squeezed along the fissure, and the lateral brow end is drawn in.
  // As a linear muscle (pulling towards one bone end) it moved one lower-lid landmark
  // sideways and was the least observable muscle of the rig; the sphincter moves the
  // lower lid up (like AU7) but also the lateral brow and the lid along x, which AU7
  // does not. The weight spares the upper lid (blink's), the rigid eye corners (fading
  // over 5 mm around them), the brow above and medial to the eye centre and everything
  // above the brows (happiness keeps the forehead and mid-brow still).
  auto eye_sphincter = [&](const LinearSpec& s, double sx, const std::string& suffix,
                           const std::string& twin) {
    MuscleSource m;
    m.name = std::string(s.name) + suffix;
    m.kind = MuscleKind::kSphincter;
    m.center = V3(sx * cx, p_.eye_y + kEyeSphincterRise, shape_.FrontZ(cx, p_.eye_y));
    m.axis_x = {1.0f, 0.0f, 0.0f};
    // The plane faces forward and down, so skin drawn up over the lower lid also comes
    // forward, following the lid's curve instead of sinking behind the eyeball.
    m.normal = {0.0f, F3(-std::sin(kEyeSphincterTiltDeg * kDegToRad)),
                F3(std::cos(kEyeSphincterTiltDeg * kDegToRad))};
    m.semi_a = F3(kEyeSphincterA);
    m.semi_b = F3(kEyeSphincterB);
    m.range_lo = 0;
    m.range_hi = F3(s.hi);
    m.action_units = {s.au};
    m.mirror_of = twin;
    const auto& skip = exclusion_.at(std::string("fixed_and_upper_lid_") + suffix.substr(1));
    const int inner = sx > 0 ? eye_inner_ : Mirror(eye_inner_);
    const int outer = sx > 0 ? eye_outer_ : Mirror(eye_outer_);
    const P3 ci = Pos(GridVertex(row_eye_, inner)), co = Pos(GridVertex(row_eye_, outer));
    std::map<uint32_t, double> mask;
    for (uint32_t v = 0; v < rig_.vertices.size(); ++v) {
      if (skip.count(v)) continue;
      const P3 q = Pos(v);
      const double ax = sx * q.x;  // on this side's |x|
      if (ax <= 0) continue;
      // A frontal cut of the ellipse (the kernel itself is 0 outside its tilted one).
      const double ex = (ax - cx) / kEyeSphincterA;
      const double ey = (q.y - p_.eye_y - kEyeSphincterRise) / kEyeSphincterB;
      if (ex * ex + ey * ey >= 1.0) continue;
      double w = 1.0 - SmoothStep(kEyeSphincterBrowFade0, kEyeSphincterBrowFade1, q.y);
      if (q.y > p_.eye_y + 8.0) w *= SmoothStep(cx + 4.0, cx + 12.0, ax);  // lateral brow only
      const double di = std::hypot(q.x - ci.x, q.y - ci.y);
      const double dd = std::hypot(q.x - co.x, q.y - co.y);
      w *= SmoothStep(0.0, 5.0, std::min(di, dd));
      if (w > 0) mask[v] = w;
    }
    m.group = m.name + "_zone";
    m.group_mode = GroupMode::kWeight;
    AddGroup(m.group, mask);
    return m;
  };
  for (const LinearSpec& s : specs) {
    const std::string n = s.name;
    if (s.au == 6) {
      rig_.muscles.push_back(eye_sphincter(s, 1.0, "_L", n + "_R"));
      rig_.muscles.push_back(eye_sphincter(s, -1.0, "_R", n + "_L"));
      continue;
    }
    rig_.muscles.push_back(linear(s, 1.0, "_L", n + "_R"));
    rig_.muscles.push_back(linear(s, -1.0, "_R", n + "_L"));
  }
  // Eyelids: blink closes the upper lid (AU45, orbicularis oculi pars palpebralis); its
  // negative range raises it (AU5, levator palpebrae superioris) — one degree of freedom,
  // because in the 68 landmarks the two are the same motion of the same points.
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const std::string s = side == 0 ? "_L" : "_R", t = side == 0 ? "_R" : "_L";
    rig_.muscles.push_back(rotation("blink" + s, {45}, {sx * cx, cy, cz}, blink_degrees_,
                                    "upper_lid" + s, -0.3f, 1.0f, "blink" + t));
  }
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const std::string s = side == 0 ? "_L" : "_R", t = side == 0 ? "_R" : "_L";
    rig_.muscles.push_back(rotation("lid_tightener" + s, {7}, {sx * cx, cy, cz},
                                    -p_.lid_raise_degrees, "lower_lid" + s, 0.0f, 1.0f,
                                    "lid_tightener" + t));
  }
  // Midline muscles.
  {
    // Mentalis pushes the chin boss and the lower lip up (a Waters linear muscle can
    // only pull towards its bone end), so it is a radial muscle: a smooth bump of
    // upward-and-forward translation centred on the chin, sparing the upper lip. The
    // centre lies 12 mm deep in the chin with a 40 mm radius, so the bump reaches the
    // chin landmarks under the boss as well as the lower lip: unlike the jaw it moves
    // the middle of the chin only, and the lip more than the gnathion.
    MuscleSource m;
    m.name = "mentalis";
    m.kind = MuscleKind::kRadial;
    const P3 a = frontal(0, my - 28.0, 12.0);
    m.attachment = V3(a.x, a.y, a.z);
    m.insertion = V3(a.x, a.y + 0.9, a.z + 0.45);
    m.radius = 40.0f;
    m.range_lo = 0.0f;
    m.range_hi = 8.0f;
    m.action_units = {17};
    std::map<uint32_t, double> mask;
    const auto& skip = exclusion_.at("fixed_and_upper_lip");
    for (uint32_t v = 0; v < rig_.vertices.size(); ++v) {
      const Vec3f& q = rig_.vertices[v];
      const double d = std::sqrt((q[0] - m.attachment[0]) * (q[0] - m.attachment[0]) +
                                 (q[1] - m.attachment[1]) * (q[1] - m.attachment[1]) +
                                 (q[2] - m.attachment[2]) * (q[2] - m.attachment[2]));
      if (!skip.count(v) && d <= m.radius) mask[v] = 1.0;
    }
    m.group = "mentalis_zone";
    m.group_mode = GroupMode::kWeight;
    AddGroup(m.group, mask);
    rig_.muscles.push_back(m);
  }
  {
    MuscleSource m;
    m.name = "orbicularis_oris";
    m.kind = MuscleKind::kSphincter;
    m.center = V3(0, my, shape_.FrontZ(0, my) - 4.0);
    m.axis_x = {1.0f, 0.0f, 0.0f};
    m.normal = {0.0f, 0.0f, 1.0f};
    m.semi_a = 32.0f;
    m.semi_b = 18.0f;
    m.range_lo = 0.0f;
    m.range_hi = 0.5f;
    m.action_units = {23, 18};
    m.group = "eyes_and_cavity";
    m.group_mode = GroupMode::kExclude;
    rig_.muscles.push_back(m);
  }
  rig_.muscles.push_back(rotation("jaw", {26, 27}, {0, p_.jaw_pivot_y, p_.jaw_pivot_z},
                                  p_.jaw_degrees, "jaw", 0.0f, 1.0f, ""));
}

// ---------------------------------------------------------------------------------------
// Feature points

int Builder::NearestGrid(double x, double y, int row_lo, int row_hi) const {
  int best = -1;
  double best_d = 1e30;
  for (int r = row_lo; r <= row_hi; ++r) {
    for (int j = 0; j < nc_; ++j) {
      if (std::fabs(theta_[j]) > 80 * kDegToRad) continue;
      const int v = GridVertex(r, j);
      const P3 q = Pos(v);
      const double d = (q.x - x) * (q.x - x) + (q.y - y) * (q.y - y);
      if (d < best_d) {
        best_d = d;
        best = v;
      }
    }
  }
  return best;
}

int Builder::InteriorColumnNear(const std::vector<int>& cols, double ax) const {
  int best = cols.front();
  double best_d = 1e30;
  for (int j : cols) {
    const double d = std::fabs(shape_.HalfWidth(p_.eye_y) * std::sin(std::fabs(theta_[j])) - ax);
    if (d < best_d) {
      best_d = d;
      best = j;
    }
  }
  return best;
}

void Builder::MakeFeaturePoints() {
  std::map<int, FeaturePointSource> by_ibug;
  auto add = [&](int ibug, const std::string& name, int v, const char* fdp, bool rigid) {
    FeaturePointSource f;
    f.name = name;
    f.vertex = static_cast<uint32_t>(v);
    f.ibug = ibug;
    f.fdp = fdp;
    f.rigid = rigid;
    by_ibug[ibug] = f;
  };
  auto mirror_vertex = [&](int v) {  // grid vertices and dups
    const int nv_grid = nr_ * nc_;
    if (v < nv_grid) return GridVertex(v / nc_, Mirror(v % nc_));
    for (int g = 0; g < nv_grid; ++g) {
      if (dup_[g] == v) return dup_[GridVertex(g / nc_, Mirror(g % nc_))];
    }
    return v;
  };
  // Jaw line 0..16: 0-3 down the side silhouette, 4-8 along the lower edge to the chin.
  int sil = 0;
  for (int j = 0; j < nc_; ++j) {
    if (std::fabs(theta_[j] + 90 * kDegToRad) < std::fabs(theta_[sil] + 90 * kDegToRad)) sil = j;
  }
  const double sil_y[4] = {28, 12, -4, -20};
  for (int k = 0; k < 4; ++k) {
    int best = 0;
    for (int r = 0; r < nr_; ++r) {
      if (std::fabs(y0_[GridVertex(r, sil)] - sil_y[k]) <
          std::fabs(y0_[GridVertex(best, sil)] - sil_y[k]))
        best = r;
    }
    const int v = GridVertex(best, sil);
    add(k, "jaw_" + std::to_string(k), v, "", false);
    add(16 - k, "jaw_" + std::to_string(16 - k), mirror_vertex(v), "", false);
  }
  const double chin_theta[5] = {-74, -56, -38, -19, 0};
  for (int k = 0; k < 5; ++k) {
    int col = 0;
    for (int j = 0; j < nc_; ++j) {
      if (std::fabs(theta_[j] - chin_theta[k] * kDegToRad) <
          std::fabs(theta_[col] - chin_theta[k] * kDegToRad))
        col = j;
    }
    const int v = GridVertex(0, col);
    add(4 + k, "jaw_" + std::to_string(4 + k), v, k == 4 ? "2.1" : "", false);
    if (k < 4) add(12 - k, "jaw_" + std::to_string(12 - k), mirror_vertex(v), "", false);
  }
  // Brows 17-21 (subject's right, x < 0: outer to inner) and 22-26 (mirror).
  const double brow_x[5] = {50, 42, 33, 25, 17}, brow_y[5] = {55, 58.5, 59.5, 58.5, 56};
  const char* brow_fdp_r[5] = {"4.6", "", "4.4", "", "4.2"};
  const char* brow_fdp_l[5] = {"4.5", "", "4.3", "", "4.1"};
  for (int k = 0; k < 5; ++k) {
    const int v = NearestGrid(-brow_x[k], brow_y[k], row_eye_, nr_ - 1);
    add(17 + k, "brow_" + std::to_string(17 + k), v, brow_fdp_r[k], false);
    add(26 - k, "brow_" + std::to_string(26 - k), mirror_vertex(v), brow_fdp_l[k], false);
  }
  // Nose bridge 27-30 (rigid), nostril base 31-35.
  const double bridge_y[4] = {45, 34, 22, 8};
  for (int k = 0; k < 4; ++k) {
    add(27 + k, "nose_" + std::to_string(27 + k), NearestGrid(0, bridge_y[k], 0, nr_ - 1),
        k == 3 ? "9.3" : "", true);
  }
  const double nostril_x[3] = {13, 6.5, 0}, nostril_y[3] = {1.5, 0.3, 0};
  for (int k = 0; k < 3; ++k) {
    const int v = NearestGrid(-nostril_x[k], nostril_y[k], row_mouth_ + 1, row_eye_);
    add(31 + k, "nostril_" + std::to_string(31 + k), v, k == 2 ? "9.15" : "", k == 2);
    if (k < 2) add(35 - k, "nostril_" + std::to_string(35 - k), mirror_vertex(v), "", false);
  }
  // Eyes. Left eye (x > 0): 42 inner corner, 43/44 upper lid, 45 outer corner, 46/47 lower.
  const double ax_in = shape_.HalfWidth(p_.eye_y) * std::sin(theta_[eye_inner_]);
  const double ax_out = shape_.HalfWidth(p_.eye_y) * std::sin(theta_[eye_outer_]);
  auto lid_col = [&](double f) {
    return InteriorColumnNear(eye_cols_, ax_in + f * (ax_out - ax_in));
  };
  const int c13 = lid_col(1.0 / 3.0), c23 = lid_col(2.0 / 3.0), cmid = lid_col(0.5);
  auto up = [&](int j) { return dup_[GridVertex(row_eye_, j)]; };
  auto lo = [&](int j) { return GridVertex(row_eye_, j); };
  add(42, "eye_42", lo(eye_inner_), "3.11", true);
  add(43, "eye_43", up(c13), "", false);
  add(44, "eye_44", up(c23), "", false);
  add(45, "eye_45", lo(eye_outer_), "3.7", true);
  add(46, "eye_46", lo(c23), "", false);
  add(47, "eye_47", lo(c13), "", false);
  add(39, "eye_39", lo(Mirror(eye_inner_)), "3.12", true);
  add(38, "eye_38", up(Mirror(c13)), "", false);
  add(37, "eye_37", up(Mirror(c23)), "", false);
  add(36, "eye_36", lo(Mirror(eye_outer_)), "3.8", true);
  add(41, "eye_41", lo(Mirror(c23)), "", false);
  add(40, "eye_40", lo(Mirror(c13)), "", false);
  // Mouth: 48/54 outer corners (one column out), 60/64 inner corners (the slit ends).
  add(48, "lip_48", GridVertex(row_mouth_, Mirror(mouth_corner_ + 1)), "8.4", false);
  add(54, "lip_54", GridVertex(row_mouth_, mouth_corner_ + 1), "8.3", false);
  add(60, "lip_60", GridVertex(row_mouth_, Mirror(mouth_corner_)), "", false);
  add(64, "lip_64", GridVertex(row_mouth_, mouth_corner_), "", false);
  const double my = p_.mouth_y;
  const double upper_x[5] = {-17, -8, 0, 8, 17}, upper_dy[5] = {5.0, 8.0, 7.0, 8.0, 5.0};
  for (int k = 0; k < 5; ++k) {
    add(49 + k, "lip_" + std::to_string(49 + k),
        NearestGrid(upper_x[k], my + upper_dy[k], row_mouth_ + 1, row_eye_), k == 2 ? "8.1" : "",
        false);
  }
  const double lower_x[5] = {17, 8, 0, -8, -17}, lower_dy[5] = {6.5, 9.5, 10, 9.5, 6.5};
  for (int k = 0; k < 5; ++k) {
    add(55 + k, "lip_" + std::to_string(55 + k),
        NearestGrid(lower_x[k], my - lower_dy[k], 0, row_mouth_ - 1), k == 2 ? "8.2" : "", false);
  }
  auto mouth_col_near = [&](double x) {
    int best = mouth_cols_.front();
    for (int j : mouth_cols_) {
      if (std::fabs(rig_.vertices[GridVertex(row_mouth_, j)][0] - x) <
          std::fabs(rig_.vertices[GridVertex(row_mouth_, best)][0] - x))
        best = j;
    }
    return best;
  };
  const double inner_x[3] = {-10, 0, 10};
  for (int k = 0; k < 3; ++k) {
    const int j = mouth_col_near(inner_x[k]);
    add(61 + k, "lip_" + std::to_string(61 + k), dup_[GridVertex(row_mouth_, j)],
        k == 1 ? "2.2" : "", false);
    const int jl = mouth_col_near(-inner_x[k]);
    add(65 + k, "lip_" + std::to_string(65 + k), GridVertex(row_mouth_, jl), k == 1 ? "2.3" : "",
        false);
  }
  for (auto& [ibug, f] : by_ibug) rig_.feature_points.push_back(f);
  // FDP points without an iBUG landmark: pupils and mid-lid points (FAPU ES and IRISD).
  auto extra = [&](const std::string& name, int v, const char* fdp) {
    FeaturePointSource f;
    f.name = name;
    f.vertex = static_cast<uint32_t>(v);
    f.fdp = fdp;
    rig_.feature_points.push_back(f);
  };
  extra("pupil_L", eyeball_first_[0], "3.5");
  extra("pupil_R", eyeball_first_[1], "3.6");
  extra("upper_lid_mid_L", up(cmid), "3.1");
  extra("upper_lid_mid_R", up(Mirror(cmid)), "3.2");
  extra("lower_lid_mid_L", lo(cmid), "3.3");
  extra("lower_lid_mid_R", lo(Mirror(cmid)), "3.4");
}

// ---------------------------------------------------------------------------------------
// Expressions (FACS prototypes; values in each muscle's units)

void Builder::MakeExpressions() {
  using C = std::vector<std::pair<std::string, float>>;
  auto both = [](const std::string& n, float v) { return C{{n + "_L", v}, {n + "_R", v}}; };
  auto join = [](std::initializer_list<C> parts) {
    C out;
    for (const C& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
  };
  auto expr = [&](const std::string& name, C c) {
    rig_.expressions.push_back({name, std::move(c)});
  };
  expr("neutral", {});
  // AU6 + AU12
  expr("happiness",
       join({both("orbicularis_oculi_orbital", 0.25f), both("zygomatic_major", 8.0f)}));
  // AU4 + AU5 + AU7 + AU23
  expr("anger", join({both("corrugator", 9.0f), both("blink", -0.25f), both("lid_tightener", 0.8f),
                      C{{"orbicularis_oris", 0.3f}}}));
  // AU1 + AU2 + AU5 + AU26
  expr("surprise", join({both("frontalis_medial", 7.0f), both("frontalis_lateral", 7.0f),
                         both("blink", -0.3f), C{{"jaw", 0.55f}}}));
  // AU1 + AU4 + AU15
  expr("sadness", join({both("frontalis_medial", 6.5f), both("corrugator", 3.5f),
                        both("depressor_anguli_oris", 6.5f)}));
  // AU1 + AU2 + AU4 + AU5 + AU20 + AU26
  expr("fear", join({both("frontalis_medial", 6.5f), both("frontalis_lateral", 4.0f),
                     both("corrugator", 3.5f), both("blink", -0.3f), both("risorius", 7.0f),
                     C{{"jaw", 0.3f}}}));
  // AU9 + AU15 + AU16
  expr("disgust",
       join({both("levator_labii_superioris_alaeque_nasi", 7.5f),
             both("depressor_anguli_oris", 4.0f), both("depressor_labii_inferioris", 5.0f)}));
  expr("blink", both("blink", 1.0f));
  expr("jaw_open", C{{"jaw", 0.7f}});
}

void Builder::Build() {
  rig_ = RigSource();
  rig_.name = "default";
  rig_.units = "mm";
  MakeColumnsAndRows();
  MakeSlits();
  MakeGrid();
  MakeTriangles();
  MakeEyeballs();
  MakeCavity();
  MakeGroups();
  MakeMuscles();
  MakeFeaturePoints();
  MakeExpressions();
}

}  // namespace

Status GenerateDefaultFace(const DefaultFaceParams& params, RigSource* out) {
  if (params.columns < 21 || params.columns % 2 == 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "riggen: columns must be odd and >= 21 (got %d)", params.columns);
  }
  if (params.rows_chin_to_mouth < 6 || params.rows_mouth_to_eye < 12 ||
      params.rows_eye_to_top < 8) {
    return Status::Error(
        StatusCode::kInvalidArgument,
        "riggen: too few rows (chin-mouth %d >= 6, mouth-eye %d >= 12, eye-top %d >= 8)",
        params.rows_chin_to_mouth, params.rows_mouth_to_eye, params.rows_eye_to_top);
  }
  if (params.eyeball_rings < 3 || params.eyeball_segments < 6) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "riggen: eyeball needs >= 3 rings and >= 6 segments (got %d, %d)",
                         params.eyeball_rings, params.eyeball_segments);
  }
  Builder b(params, out);
  b.Build();
  return Status::Ok();
}

Status WriteDefaultFace(const DefaultFaceParams& params, const std::string& dir) {
  RigSource rig;
  MYOFACE_RETURN_IF_ERROR(GenerateDefaultFace(params, &rig));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return Status::Error(StatusCode::kIoError, "riggen: cannot create %s: %s", dir.c_str(),
                         ec.message().c_str());
  }
  rigc::RigJsonMesh mesh;
  mesh.obj_path = (std::filesystem::path(dir) / "face.obj").string();
  return rigc::WriteRigJson(rig, (std::filesystem::path(dir) / "rig.json").string(), mesh);
}

}  // namespace myoface::riggen
