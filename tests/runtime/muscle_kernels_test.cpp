// Every muscle kind's influence table against the formula of docs/model-format.md, written
// here a second time in double precision (the kernels are not called for the reference).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/rig_compiler.h"
#include "myoface/runtime/rig_validate.h"
#include "reference_kernels.h"
#include "test_rigs.h"

namespace myoface {
namespace {

using namespace test;  // NOLINT: reference formulas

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
