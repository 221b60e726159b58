// Every muscle kind's influence table against the formula of docs/model-format.md, written
// here a second time in double precision (the kernels are not called for the reference).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/rig_compiler.h"
#include "myoface/runtime/rig_validate.h"
#include "test_rigs.h"

namespace myoface {
namespace {

using D3 = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;

D3 Sub(const Vec3f& a, const Vec3f& b) { return {double(a[0]) - b[0], double(a[1]) - b[1], double(a[2]) - b[2]}; }
double Dot(const D3& a, const D3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double Len(const D3& a) { return std::sqrt(Dot(a, a)); }

// Seed eq. (1)-(2) with the published pi/2 and 1/Rs.
D3 RefLinear(const MuscleSource& m, const Vec3f& p) {
  const D3 v = Sub(p, m.attachment), mv = Sub(m.insertion, m.attachment);
  const double d = Len(v);
  if (d == 0.0 || d > m.fall_end) return {0, 0, 0};
  const double mu = std::acos(std::max(-1.0, std::min(1.0, Dot(v, mv) / (d * Len(mv)))));
  if (mu > m.zone_deg * kPi / 180.0) return {0, 0, 0};
  const double r = d < m.fall_start ? std::cos((1.0 - d / m.fall_start) * kPi / 2)
                                    : std::cos((d - m.fall_start) / (m.fall_end - m.fall_start) * kPi / 2);
  const double a = std::cos(mu);
  return {a * r * -v[0] / d, a * r * -v[1] / d, a * r * -v[2] / d};
}

// ../shared/reference/waters-face/README.md
D3 RefGeoface(const MuscleSource& m, const Vec3f& p) {
  const D3 v = Sub(p, m.attachment), mv = Sub(m.insertion, m.attachment);
  const double d = Len(v);
  const double cos_mu = d > 0 ? Dot(v, mv) / (d * Len(mv)) : 0;
  const double cos_zone = std::cos(m.zone_deg * kPi / 180.0);
  if (!(d > 0) || cos_mu < cos_zone || d > m.fall_end) return {0, 0, 0};
  const double r = d < m.fall_start ? 1.0 : std::cos(kPi / 2 * (d - m.fall_start) / (m.fall_end - m.fall_start));
  const double k = (cos_mu / cos_zone - 1.0) * r;
  return {-k * v[0], -k * v[1], -k * v[2]};
}

// Seed eq. (3).
D3 RefRadial(const MuscleSource& m, const Vec3f& p) {
  const D3 r = Sub(p, m.attachment), mv = Sub(m.insertion, m.attachment);
  const double len = Len(r);
  if (len > m.radius) return {0, 0, 0};
  const double b = std::cos(kPi / 2 * len / m.radius);
  return {b * mv[0], b * mv[1], b * mv[2]};
}

D3 RefSphincter(const MuscleSource& m, const Vec3f& p) {
  D3 n = {m.normal[0], m.normal[1], m.normal[2]};
  const double nl = Len(n);
  for (double& x : n) x /= nl;
  D3 u = {m.axis_x[0], m.axis_x[1], m.axis_x[2]};
  const double un = Dot(u, n);
  for (int a = 0; a < 3; ++a) u[a] -= un * n[a];
  const double ul = Len(u);
  for (double& x : u) x /= ul;
  const D3 v = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  const D3 q = Sub(p, m.center);
  const double dx = Dot(q, u), dy = Dot(q, v);
  const double e = std::sqrt((dx / m.semi_a) * (dx / m.semi_a) + (dy / m.semi_b) * (dy / m.semi_b));
  if (e >= 1.0) return {0, 0, 0};
  const double s = -std::cos(e * kPi / 2);
  return {s * (dx * u[0] + dy * v[0]), s * (dx * u[1] + dy * v[1]), s * (dx * u[2] + dy * v[2])};
}

D3 Reference(const MuscleSource& m, const Vec3f& p) {
  switch (m.kind) {
    case MuscleKind::kLinear: return RefLinear(m, p);
    case MuscleKind::kGeoface: return RefGeoface(m, p);
    case MuscleKind::kRadial: return RefRadial(m, p);
    case MuscleKind::kSphincter: return RefSphincter(m, p);
    default: return {0, 0, 0};
  }
}

// Group weight of vertex v for muscle m, from the source (JSON semantics).
double GroupWeight(const RigSource& rig, const MuscleSource& m, uint32_t v) {
  if (m.group.empty()) return 1.0;
  for (const auto& g : rig.groups)
    if (g.name == m.group) {
      for (const auto& mem : g.members)
        if (mem.first == v) return m.group_mode == GroupMode::kExclude ? 0.0 : mem.second;
      return m.group_mode == GroupMode::kExclude ? 1.0 : 0.0;
    }
  return 0.0;
}

class KernelTableTest : public ::testing::Test {
 protected:
  void SetUp() override {
    src_ = test::MakeAllKindsRig();
    loaded_ = test::CompileAndLoad(src_);
    ASSERT_NE(loaded_.rig, nullptr);
  }
  // The table of muscle i expanded to one displacement per vertex (0 where absent).
  std::vector<D3> Dense(int i) const {
    std::vector<D3> d(src_.vertices.size(), D3{0, 0, 0});
    uint32_t n = 0;
    const InfluenceEntry* e = loaded_.rig->influence(i, &n);
    for (uint32_t k = 0; k < n; ++k) d[e[k].vertex] = {e[k].d[0], e[k].d[1], e[k].d[2]};
    return d;
  }
  RigSource src_;
  test::LoadedRig loaded_;
};

TEST_F(KernelTableTest, EveryKindMatchesTheFormulaAtEveryVertex) {
  for (int i = 0; i < static_cast<int>(src_.muscles.size()); ++i) {
    const MuscleSource& m = src_.muscles[i];
    if (m.kind == MuscleKind::kRotation) continue;
    const std::vector<D3> table = Dense(i);
    int moved = 0;
    for (uint32_t v = 0; v < src_.vertices.size(); ++v) {
      const D3 ref = Reference(m, src_.vertices[v]);
      const double w = GroupWeight(src_, m, v);
      for (int a = 0; a < 3; ++a) {
        const double want = w * ref[a];
        ASSERT_NEAR(table[v][a], want, 1e-5 * std::max(1.0, std::fabs(want)))
            << m.name << " vertex " << v << " axis " << a;
      }
      moved += Len(table[v]) > 0;
    }
    EXPECT_GT(moved, 3) << m.name << " moves almost nothing: the fixture is wrong";
  }
}

TEST_F(KernelTableTest, LinearZoneBorderFallOffAndAttachment) {
  const MuscleSource& m = src_.muscles[0];
  const std::vector<D3> t = Dense(0);
  const uint32_t inside = 441, outside = 442;  // 29.9 and 30.1 degrees at D = 5
  EXPECT_GT(Len(t[inside]), 0.5);
  EXPECT_EQ(Len(t[outside]), 0.0);
  // Grid vertex (-4, 0) is the attachment: D = 0 does not move.
  const uint32_t attach = 10 * 21 + 2;
  EXPECT_FLOAT_EQ(src_.vertices[attach][0], m.attachment[0]);
  EXPECT_EQ(Len(t[attach]), 0.0);
  // On the axis at D = Rs = 3, (-1, 0): a = 1, r = 1, unit pull towards V1 (-x).
  const uint32_t at_rs = 10 * 21 + 8;
  EXPECT_NEAR(t[at_rs][0], -1.0, 1e-6);
  EXPECT_NEAR(t[at_rs][1], 0.0, 1e-6);
  // At D = Rf = 7, (3, 0): r = cos(pi/2) = 0; beyond, (3.5, 0) and (4, 0): outside.
  EXPECT_NEAR(Len(t[10 * 21 + 16]), 0.0, 1e-6);
  EXPECT_EQ(Len(t[10 * 21 + 17]), 0.0);
  EXPECT_EQ(Len(t[10 * 21 + 18]), 0.0);
  // Halfway up the fall-off, D = 1.5 on the axis (-2.5, 0): r = cos(pi/4).
  EXPECT_NEAR(t[10 * 21 + 5][0], -std::cos(kPi / 4), 1e-6);
}

TEST_F(KernelTableTest, GeofaceGrowsWithDistanceAndIgnoresItsAttachment) {
  const std::vector<D3> t = Dense(1);
  EXPECT_EQ(Len(t[444]), 0.0) << "vertex at the attachment (D = 0) must not move";
  // On the muscle axis cos mu = 1: the displacement is (1/cos 40 - 1) (A - P), r = 1 for D < fs.
  const MuscleSource& m = src_.muscles[1];
  const Vec3f p = {3.0f, 0.8f, 0.6f};  // not a mesh vertex: check the kernel itself
  const MuscleParams params = MuscleParamsFrom(m);
  float pp[3] = {p[0], p[1], p[2]}, d[3];
  GeofaceMuscleDisplacement(params, pp, d);
  const D3 ref = RefGeoface(m, p);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d[a], ref[a], 1e-6);
}

TEST_F(KernelTableTest, RadialEdgeAndCentre) {
  const std::vector<D3> t = Dense(2);
  // Centre (0,0): b = 1, full muscle vector (0,0,1) times the group weight 0.25.
  EXPECT_NEAR(t[220][2], 0.25, 1e-6);
  // |r| = 2.5 = r_i at (2.5, 0): cos(pi/2) = 0.
  EXPECT_NEAR(Len(t[10 * 21 + 15]), 0.0, 1e-6);
  // Below y = 0 the weighted group gives 0 even inside the radius.
  EXPECT_EQ(Len(t[9 * 21 + 10]), 0.0);
}

TEST_F(KernelTableTest, SphincterPullsInPlaneAndExcludesItsGroup) {
  const std::vector<D3> t = Dense(3);
  EXPECT_EQ(Len(t[445]), 0.0) << "point above the centre has no in-plane offset";
  // Vertex (2, -1): inside the ellipse, pulled towards the centre (-x mostly), z untouched.
  const uint32_t v = 8 * 21 + 14;
  EXPECT_LT(t[v][0], 0.0);
  EXPECT_EQ(t[v][2], 0.0);
  // Column i = 12 (x = 1) is the excluded rim group: the centre column does not move.
  EXPECT_EQ(Len(t[7 * 21 + 12]), 0.0);
  // And the rotation muscle has no displacement table at all.
  uint32_t n = 99;
  loaded_.rig->influence(4, &n);
  EXPECT_EQ(n, 0u);
}

TEST(MuscleKernels, RotatePointQuarterTurnIsExact) {
  const float pivot[3] = {1, 0, 0}, axis[3] = {0, 0, 1}, p[3] = {2, 0, 5};
  float out[3];
  RotatePoint(pivot, axis, static_cast<float>(kPi / 2), p, out);
  EXPECT_NEAR(out[0], 1.0f, 1e-6);
  EXPECT_NEAR(out[1], 1.0f, 1e-6);
  EXPECT_NEAR(out[2], 5.0f, 1e-6);
}

TEST(MuscleKernels, RotationKindHasNoDisplacementField) {
  MuscleParams m;
  m.kind = MuscleKind::kRotation;
  const float p[3] = {1, 2, 3};
  float d[3] = {7, 7, 7};
  MuscleDisplacement(m, p, d);
  EXPECT_EQ(d[0], 0.0f);
  EXPECT_EQ(d[1], 0.0f);
  EXPECT_EQ(d[2], 0.0f);
}

TEST(MuscleKernels, DegenerateMuscleIsACompileError) {
  RigSource rig = test::MakeGridRig(3, 1.0f);
  MuscleSource m;
  m.name = "flat";
  m.kind = MuscleKind::kGeoface;
  m.attachment = m.insertion = {0.5f, 0.5f, 0.0f};
  m.zone_deg = 30;
  m.fall_start = 1;
  m.fall_end = 2;
  rig.muscles.push_back(m);
  std::vector<uint8_t> blob{1, 2, 3};
  const Status st = CompileRig(rig, &blob);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(st.message()).find("flat"), std::string::npos) << st.message();
  EXPECT_NE(std::string(st.message()).find("zero length"), std::string::npos) << st.message();
  EXPECT_TRUE(blob.empty());
}

}  // namespace
}  // namespace myoface
