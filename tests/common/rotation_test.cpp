// The one rotation (core/rotation.h) and the angle constants (core/math_constants.h)
// against what they replaced, so that moving them changed no result: the constants bit
// for bit equal to the literals of the old copies; RotationMatrix bit for bit equal to the
// solver binding's old function and to the deformer's old column construction (both
// reproduced here as they were) on a grid of axes and angles; and everything within a few
// float ulps of a long-double Rodrigues written independently.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>

#include "myoface/core/math_constants.h"
#include "myoface/core/rotation.h"

namespace myoface {
namespace {

template <typename T>
bool SameBits(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(MathConstants, EqualTheLiteralsTheyReplacedBitForBit) {
  // runtime (deformer, binding, kernels) and the float solver copies
  EXPECT_TRUE(SameBits(kDegToRadF, 0.01745329251994329577f));
  EXPECT_TRUE(SameBits(kHalfPiF, 1.57079632679489661923f));
  EXPECT_TRUE(SameBits(kDegToRadF, 3.14159265358979f / 180.0f));  // solver_accuracy
  EXPECT_TRUE(SameBits(kPiF, 3.14159265358979f));                 // one_euro_filter
  EXPECT_TRUE(SameBits(kRadToDegF, 57.2957795130823f));  // contraction_solver, eye_estimator
  // the double copies: sinks, rasterizer, riggen
  EXPECT_TRUE(SameBits(kPi, 3.14159265358979323846));
  EXPECT_TRUE(SameBits(kDegToRad, 3.14159265358979323846 / 180.0));
  EXPECT_TRUE(SameBits(kRadToDeg, 57.29577951308232));  // ifacialmocap_encoder, face_shape
}

// The solver binding's RotationMatrix before it moved to core/.
void OldBindingMatrix(const float k[3], float t, float r[9]) {
  const float c = std::cos(t), s = std::sin(t), v = 1.0f - c;
  r[0] = c + k[0] * k[0] * v;
  r[1] = k[0] * k[1] * v - k[2] * s;
  r[2] = k[0] * k[2] * v + k[1] * s;
  r[3] = k[1] * k[0] * v + k[2] * s;
  r[4] = c + k[1] * k[1] * v;
  r[5] = k[1] * k[2] * v - k[0] * s;
  r[6] = k[2] * k[0] * v - k[1] * s;
  r[7] = k[2] * k[1] * v + k[0] * s;
  r[8] = c + k[2] * k[2] * v;
}

// The deformer's column construction before it used core/, four-float lanes as it was,
// returned row-major.
typedef float V4 __attribute__((vector_size(16)));
void OldDeformerMatrix(const float k[3], float t, float r[9]) {
  const V4 e[3] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  const V4 kk[3] = {{k[0] * k[0], k[1] * k[0], k[2] * k[0], 0},
                    {k[0] * k[1], k[1] * k[1], k[2] * k[1], 0},
                    {k[0] * k[2], k[1] * k[2], k[2] * k[2], 0}};
  const V4 kx[3] = {{0, k[2], -k[1], 0}, {-k[2], 0, k[0], 0}, {k[1], -k[0], 0, 0}};
  const float cs = std::cos(t), sn = std::sin(t), v = 1.0f - cs;
  for (int b = 0; b < 3; ++b) {
    const V4 col = cs * e[b] + v * kk[b] + sn * kx[b];
    for (int a = 0; a < 3; ++a) r[3 * a + b] = col[a];
  }
}

// RotatePoint (runtime/muscle_kernels) before it used core/: the vector form.
void OldRotatePoint(const float pivot[3], const float k[3], float t, const float p[3],
                    float out[3]) {
  const float v[3] = {p[0] - pivot[0], p[1] - pivot[1], p[2] - pivot[2]};
  const float kv[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2],
                       k[0] * v[1] - k[1] * v[0]};
  const float c = std::cos(t), s = std::sin(t);
  const float kd = (k[0] * v[0] + k[1] * v[1] + k[2] * v[2]) * (1.0f - c);
  for (int a = 0; a < 3; ++a) out[a] = pivot[a] + v[a] * c + kv[a] * s + k[a] * kd;
}

// Independent reference: the matrix in long double from the same float axis and angle.
void ReferenceMatrix(const float kf[3], float tf, long double r[9]) {
  const long double k[3] = {kf[0], kf[1], kf[2]}, t = tf;
  const long double c = std::cos(t), s = std::sin(t), v = 1 - c;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r[3 * a + b] = (a == b ? c : 0) + k[a] * k[b] * v;
  r[1] -= k[2] * s;
  r[2] += k[1] * s;
  r[3] += k[2] * s;
  r[5] -= k[0] * s;
  r[6] -= k[1] * s;
  r[7] += k[0] * s;
}

// Unit axes over a grid of directions (float-normalised, as the runtime's are) and
// angles over more than a full turn each way, including 0, +-pi/2 and +-pi.
template <typename Fn>
void ForEachAxisAndAngle(Fn&& fn) {
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int l = -3; l <= 3; ++l) {
        if (i == 0 && j == 0 && l == 0) continue;
        float k[3] = {0.37f * i, 0.52f * j + 0.01f * i, 0.61f * l};
        const float n = std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
        for (float& x : k) x /= n;
        for (int a = -40; a <= 40; ++a) fn(k, a * (kPiF / 16.0f) + (a % 3) * 0.0173f);
      }
}

TEST(Rotation, MatrixIsBitForBitTheOldBindingAndDeformerCopies) {
  int cases = 0, binding_diff = 0, deformer_diff = 0;
  ForEachAxisAndAngle([&](const float k[3], float t) {
    float now[9], binding[9], deformer[9];
    RotationMatrix(k, t, now);
    OldBindingMatrix(k, t, binding);
    OldDeformerMatrix(k, t, deformer);
    ++cases;
    // The old deformer could produce +0 where the binding produced -0 (it added c*0 and
    // s*0 terms); a zero's sign cannot change a rotated point, so zeros compare by value.
    for (int e = 0; e < 9; ++e) {
      binding_diff += SameBits(now[e], binding[e]) ? 0 : 1;
#if defined(__FP_FAST_FMAF)
      // A target with fused multiply-add (aarch64): GCC contracts a*b + c in both forms,
      // but the four-lane column sum and the scalar elements fuse different products, so
      // they round apart by an ulp or so. There the deformer's results moved in their
      // last bits with the change; the binding's scalar form still agrees bit for bit.
      deformer_diff += std::fabs(now[e] - deformer[e]) <= 4 * FLT_EPSILON ? 0 : 1;
#else
      deformer_diff +=
          (now[e] == 0.0f ? deformer[e] == 0.0f : SameBits(now[e], deformer[e])) ? 0 : 1;
#endif
    }
  });
  EXPECT_GT(cases, 20000);
  EXPECT_EQ(binding_diff, 0);
  EXPECT_EQ(deformer_diff, 0);
}

TEST(Rotation, WithinAFewUlpsOfALongDoubleReference) {
  double worst_matrix = 0, worst_point = 0, worst_old_point = 0;
  ForEachAxisAndAngle([&](const float k[3], float t) {
    float r[9];
    long double ref[9];
    RotationMatrix(k, t, r);
    ReferenceMatrix(k, t, ref);
    for (int e = 0; e < 9; ++e)
      worst_matrix = std::fmax(worst_matrix, static_cast<double>(std::fabs(r[e] - ref[e])));
    const float pivot[3] = {1.5f, -2.0f, 0.25f}, p[3] = {-3.0f, 4.0f, 2.5f};
    float q[3], old_q[3];
    RotateAboutPivot(r, pivot, p, q);
    OldRotatePoint(pivot, k, t, p, old_q);
    for (int a = 0; a < 3; ++a) {
      long double want = pivot[a];
      for (int b = 0; b < 3; ++b)
        want += ref[3 * a + b] * (static_cast<long double>(p[b]) - pivot[b]);
      worst_point = std::fmax(worst_point, static_cast<double>(std::fabs(q[a] - want)));
      worst_old_point = std::fmax(worst_old_point, static_cast<double>(std::fabs(old_q[a] - want)));
    }
  });
  std::printf("largest error: matrix element %.3g, point %.3g (old vector form %.3g)\n",
              worst_matrix, worst_point, worst_old_point);
  // Elements are at most 1: a few ulps of 1. Points are |p - pivot| = 7.6 from the pivot,
  // with coordinates up to 4: a few ulps of 8.
  EXPECT_LE(worst_matrix, 4 * FLT_EPSILON);
  EXPECT_LE(worst_point, 8 * 8 * FLT_EPSILON);
  // The matrix form replaced RotatePoint's vector form: no less accurate than it.
  EXPECT_LE(worst_point, 2 * worst_old_point + 8 * FLT_EPSILON);
}

}  // namespace
}  // namespace myoface
