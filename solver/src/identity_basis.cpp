#include "identity_basis.h"

#include <algorithm>
#include <cmath>

namespace myoface::solver_detail {

namespace {

/// How one mode moves a range of iBUG-68 landmarks: dy per unit (model y up), and dx as a
/// horizontal stretch about the midline with 1 unit at the reference landmarks' |x|.
struct ModeSpec {
  int first, last;  ///< iBUG-68 range, inclusive.
  float dy;         ///< vertical shift per unit
  bool stretch_x;   ///< horizontal stretch, 1 unit at |x| of ref_a / ref_b
  int ref_a, ref_b;
  int mode;  ///< which mode this range belongs to
};

// Each mode's spread (1 sd, mm) is about twice the adult one (Farkas 1994) because it
// also carries how far the rig's own face sits from a population mean and how dlib
// places its points on a real face. Eye opening and lip thickness are tight: they are
// what blinks and lip muscles move.
constexpr float kModeSd[] = {
    3.0f,  // 0 brow height above the eyes
    3.0f,  // 1 brow spread
    1.5f,  // 2 eye opening
    2.5f,  // 3 eye span
    3.0f,  // 4 nose length
    2.0f,  // 5 nose width
    3.0f,  // 6 mouth height
    3.0f,  // 7 mouth width
    1.5f,  // 8 lip thickness
    4.0f,  // 9 chin length
    4.0f,  // 10 jaw width
};
constexpr int kNumModes = static_cast<int>(sizeof(kModeSd) / sizeof(kModeSd[0]));
static_assert(kNumModes <= kMaxIdentityModes, "identity modes exceed kMaxIdentityModes");

constexpr ModeSpec kSpecs[] = {
    {17, 26, 1.0f, false, 0, 0, 0},   {17, 26, 0.0f, true, 17, 26, 1},
    {37, 38, 0.5f, false, 0, 0, 2},   {43, 44, 0.5f, false, 0, 0, 2},
    {40, 41, -0.5f, false, 0, 0, 2},  {46, 47, -0.5f, false, 0, 0, 2},
    {36, 47, 0.0f, true, 36, 45, 3},  {31, 35, -1.0f, false, 0, 0, 4},
    {30, 30, -0.67f, false, 0, 0, 4}, {29, 29, -0.33f, false, 0, 0, 4},
    {31, 35, 0.0f, true, 31, 35, 5},  {48, 67, -1.0f, false, 0, 0, 6},
    {48, 67, 0.0f, true, 48, 54, 7},  {49, 53, 0.5f, false, 0, 0, 8},
    {55, 59, -0.5f, false, 0, 0, 8},  {0, 16, 0.0f, true, 0, 16, 10},
};

}  // namespace

void BuildIdentityBasis(const SolverModel& model, int landmark_count, IdentityBasis* out) {
  *out = IdentityBasis();
  const int L = model.num_points;
  if (landmark_count != 68) return;
  int point_of[68];
  for (int& p : point_of) p = -1;
  for (int k = 0; k < L; ++k) {
    const int li = model.landmark_index[k];
    if (li >= 0 && li < 68) point_of[li] = k;
  }
  for (int p : point_of) {
    if (p < 0) return;  // the modes need every landmark
  }
  auto x = [&](int li) { return model.neutral_xyz[3 * point_of[li]]; };
  auto y = [&](int li) { return model.neutral_xyz[3 * point_of[li] + 1]; };
  out->num_modes = kNumModes;
  for (int j = 0; j < kNumModes; ++j) out->sd[j] = kModeSd[j];
  for (const ModeSpec& s : kSpecs) {
    const float ref = 0.5f * (std::fabs(x(s.ref_a)) + std::fabs(x(s.ref_b)));
    for (int li = s.first; li <= s.last; ++li) {
      float* d = out->basis + (s.mode * L + point_of[li]) * 3;
      d[1] += s.dy;
      if (s.stretch_x && ref > 0.0f) d[0] += x(li) / ref;
    }
  }
  // Chin length: the jaw contour below the eye corners lengthens, the chin by one unit.
  {
    const float top = 0.5f * (y(36) + y(45)), chin = y(8);
    if (top > chin) {
      for (int li = 0; li <= 16; ++li) {
        const float t = std::max(0.0f, (top - y(li)) / (top - chin));
        out->basis[(9 * L + point_of[li]) * 3 + 1] -= t;
      }
    }
  }
  int count = 0;
  for (int k = 0; k < L; ++k) {
    out->start[k] = count;
    for (int j = 0; j < kNumModes; ++j) {
      const float* d = out->basis + (j * L + k) * 3;
      if (d[0] != 0.0f || d[1] != 0.0f || d[2] != 0.0f) out->modes[count++] = j;
    }
  }
  out->start[L] = count;
}

}  // namespace myoface::solver_detail
