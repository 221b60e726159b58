// Deformer: table sum vs the formulas, exact rotations in rig order, the sequential mode of
// the original program, normals, errors, and zero heap allocations per call.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.h"
#include "myoface/runtime/deformer.h"
#include "reference_kernels.h"
#include "test_rigs.h"

namespace myoface {
namespace {

using test::D3;
using test::kPi;

struct Posed {
  test::LoadedRig loaded;
  std::vector<unsigned char> scratch;
  std::unique_ptr<Arena> arena;
  Deformer deformer;
};

// Loads `src` and initialises a deformer on it (the Posed object must not move afterwards).
void Prepare(const RigSource& src, Posed* p) {
  p->loaded = test::CompileAndLoad(src);
  ASSERT_NE(p->loaded.rig, nullptr);
  p->scratch.resize(Deformer::ArenaBytes(*p->loaded.rig));
  p->arena = std::make_unique<Arena>(p->scratch.data(), p->scratch.size());
  const Status st = p->deformer.Init(*p->loaded.rig, p->arena.get());
  ASSERT_TRUE(st.ok()) << st.message();
}

// Rotates p about the (unit) axis through pivot by t, in double, via the rotation matrix.
D3 RefRotate(const Vec3f& pivot, D3 k, double t, const D3& p) {
  const double n = test::Len(k);
  for (double& x : k) x /= n;
  const double c = std::cos(t), s = std::sin(t), v = 1 - c;
  const double R[3][3] = {
      {c + k[0] * k[0] * v, k[0] * k[1] * v - k[2] * s, k[0] * k[2] * v + k[1] * s},
      {k[1] * k[0] * v + k[2] * s, c + k[1] * k[1] * v, k[1] * k[2] * v - k[0] * s},
      {k[2] * k[0] * v - k[1] * s, k[2] * k[1] * v + k[0] * s, c + k[2] * k[2] * v}};
  const D3 q = {p[0] - pivot[0], p[1] - pivot[1], p[2] - pivot[2]};
  D3 out;
  for (int a = 0; a < 3; ++a) out[a] = pivot[a] + R[a][0] * q[0] + R[a][1] * q[1] + R[a][2] * q[2];
  return out;
}

// The whole model in double: x0 + sum c_i w D_i(x0), then rotations in rig order.
std::vector<D3> RefDeform(const RigSource& src, const std::vector<float>& c) {
  std::vector<D3> x(src.vertices.size());
  for (size_t v = 0; v < x.size(); ++v) {
    x[v] = {src.vertices[v][0], src.vertices[v][1], src.vertices[v][2]};
    for (size_t i = 0; i < src.muscles.size(); ++i) {
      if (src.muscles[i].kind == MuscleKind::kRotation) continue;
      const D3 d = test::Reference(src.muscles[i], src.vertices[v]);
      const double w = test::GroupWeight(src, src.muscles[i], static_cast<uint32_t>(v)) * c[i];
      for (int a = 0; a < 3; ++a) x[v][a] += w * d[a];
    }
  }
  for (size_t i = 0; i < src.muscles.size(); ++i) {
    const MuscleSource& m = src.muscles[i];
    if (m.kind != MuscleKind::kRotation) continue;
    for (size_t v = 0; v < x.size(); ++v) {
      const double w = test::GroupWeight(src, m, static_cast<uint32_t>(v));
      if (w == 0) continue;
      x[v] = RefRotate(m.pivot, {m.axis[0], m.axis[1], m.axis[2]},
                       c[i] * m.degrees_per_unit * kPi / 180 * w, x[v]);
    }
  }
  return x;
}

TEST(Deformer, TablesMatchTheModelInDoublePrecision) {
  const RigSource src = test::MakeAllKindsRig();
  Posed p;
  Prepare(src, &p);
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> out(src.vertices.size() * 3);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<float> c(src.muscles.size());
    for (float& x : c) x = u(rng);
    ASSERT_TRUE(p.deformer.Deform(c.data(), out.data()).ok());
    const std::vector<D3> ref = RefDeform(src, c);
    for (size_t v = 0; v < ref.size(); ++v)
      for (int a = 0; a < 3; ++a)
        ASSERT_NEAR(out[3 * v + a], ref[v][a], 2e-5) << "trial " << trial << " vertex " << v;
  }
}

TEST(Deformer, DirectModeEqualsTables) {
  const RigSource src = test::MakeAllKindsRig();
  Posed p;
  Prepare(src, &p);
  const std::vector<float> c = {0.7f, 0.4f, 0.9f, 0.5f, 0.6f, -0.3f};
  std::vector<float> tables(src.vertices.size() * 3), direct(tables.size());
  ASSERT_TRUE(p.deformer.Deform(c.data(), tables.data()).ok());
  p.deformer.set_mode(DeformMode::kDirect);
  ASSERT_TRUE(p.deformer.Deform(c.data(), direct.data()).ok());
  for (size_t k = 0; k < tables.size(); ++k) ASSERT_NEAR(tables[k], direct[k], 1e-6) << k;
}

// One vertex at (2,0,0) rotated a quarter turn about z through (1,0,0) lands on (1,1,0);
// a vertex with weight 0.5 turns by 45 degrees.
TEST(Deformer, RotationIsExactRodrigues) {
  RigSource src;
  src.name = "hinge";
  src.vertices = {{2, 0, 0}, {3, 0, 0}, {0, 0, 0}};
  src.triangles = {{0, 1, 2}};
  src.groups = {{"g", {{0, 1.0f}, {1, 0.5f}}}};
  MuscleSource m;
  m.name = "hinge";
  m.kind = MuscleKind::kRotation;
  m.pivot = {1, 0, 0};
  m.axis = {0, 0, 3};
  m.degrees_per_unit = 90;
  m.group = "g";
  m.range_lo = -1;
  m.range_hi = 2;
  src.muscles = {m};
  Posed p;
  Prepare(src, &p);
  float out[9];
  const float one = 1.0f;
  ASSERT_TRUE(p.deformer.Deform(&one, out).ok());
  EXPECT_NEAR(out[0], 1.0f, 1e-6);
  EXPECT_NEAR(out[1], 1.0f, 1e-6);
  EXPECT_NEAR(out[2], 0.0f, 1e-6);
  EXPECT_NEAR(out[3], 1.0f + 2.0f * std::sqrt(0.5f), 1e-6);
  EXPECT_NEAR(out[4], 2.0f * std::sqrt(0.5f), 1e-6);
  EXPECT_EQ(out[6], 0.0f);  // not in the group
  const float two = 2.0f;   // half turn: (2,0,0) -> (0,0,0); not a linearisation
  ASSERT_TRUE(p.deformer.Deform(&two, out).ok());
  EXPECT_NEAR(out[0], 0.0f, 1e-6);
  EXPECT_NEAR(out[1], 0.0f, 1e-6);
  // Distances to the axis are preserved exactly (rigid motion) at any angle.
  const float odd = 0.37f;
  ASSERT_TRUE(p.deformer.Deform(&odd, out).ok());
  EXPECT_NEAR(std::hypot(out[3] - 1.0f, out[4]), 2.0f, 1e-6);
}

// Deform builds one matrix per distinct weight of a rotation group and looks each vertex's
// up: weights repeating out of vertex order, 0, 1 and near-equal ones, two rotation muscles
// over the same vertices, all against the double-precision Rodrigues reference.
TEST(Deformer, RotationGroupsWithRepeatedWeightsMatchRodrigues) {
  RigSource src;
  src.name = "lids";
  const float levels[] = {0.25f, 1.0f, 0.0f, 0.5f, 0.25f, 0.2500001f, 1.0f, 0.75f};
  VertexGroupSource g{"lid", {}}, h{"jaw", {}};
  for (uint32_t v = 0; v < 64; ++v) {
    src.vertices.push_back(
        {static_cast<float>(v % 8), static_cast<float>(v / 8), 0.1f * static_cast<float>(v % 3)});
    g.members.push_back({v, levels[v % 8]});
    if (v % 3 != 0) h.members.push_back({v, levels[(v / 3) % 8]});
  }
  for (uint32_t v = 0; v + 9 < 64; v += 9) src.triangles.push_back({v, v + 1, v + 8});
  src.groups = {g, h};
  MuscleSource lid;
  lid.name = "lid";
  lid.kind = MuscleKind::kRotation;
  lid.pivot = {3, 3, -1};
  lid.axis = {1, 0.2f, 0};
  lid.degrees_per_unit = 40;
  lid.group = "lid";
  lid.range_lo = -1;
  lid.range_hi = 2;
  MuscleSource jaw = lid;
  jaw.name = "jaw";
  jaw.pivot = {0, 8, 2};
  jaw.axis = {0, 0, 1};
  jaw.degrees_per_unit = 25;
  jaw.group = "jaw";
  src.muscles = {lid, jaw};
  Posed p;
  Prepare(src, &p);
  std::vector<float> out(src.vertices.size() * 3);
  for (const std::vector<float>& c :
       {std::vector<float>{1.0f, 0.0f}, std::vector<float>{0.0f, -0.6f},
        std::vector<float>{1.7f, 0.9f}, std::vector<float>{-0.3f, 2.0f}}) {
    ASSERT_TRUE(p.deformer.Deform(c.data(), out.data()).ok());
    const std::vector<D3> ref = RefDeform(src, c);
    for (size_t v = 0; v < ref.size(); ++v)
      for (int a = 0; a < 3; ++a)
        ASSERT_NEAR(out[3 * v + a], ref[v][a], 2e-5)
            << "c " << c[0] << "," << c[1] << " vertex " << v;
  }
}

// Rotations act on the linearly displaced vertices, and in rig order (they do not commute).
TEST(Deformer, RotationsFollowTheLinearSumInRigOrder) {
  RigSource src;
  src.name = "order";
  src.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  src.triangles = {{0, 1, 2}};
  src.groups = {{"all", {{0, 1.0f}, {1, 1.0f}, {2, 1.0f}}}};
  MuscleSource rad;
  rad.name = "push";
  rad.kind = MuscleKind::kRadial;
  rad.attachment = {1, 0, 0};
  rad.insertion = {1, 0, 1};
  rad.radius = 2;
  MuscleSource rz;
  rz.name = "rz";
  rz.kind = MuscleKind::kRotation;
  rz.axis = {0, 0, 1};
  rz.degrees_per_unit = 90;
  rz.group = "all";
  MuscleSource rx = rz;
  rx.name = "rx";
  rx.axis = {1, 0, 0};
  src.muscles = {rz, rad, rx};
  Posed p;
  Prepare(src, &p);
  const std::vector<float> c = {1.0f, 0.5f, 1.0f};
  float out[9];
  ASSERT_TRUE(p.deformer.Deform(c.data(), out).ok());
  // Vertex 1 (1,0,0): radial centre, b = 1: + 0.5 * (0,0,1) -> (1,0,0.5); rz 90: (0,1,0.5);
  // rx 90: (0,-0.5,1).
  EXPECT_NEAR(out[3], 0.0f, 1e-6);
  EXPECT_NEAR(out[4], -0.5f, 1e-6);
  EXPECT_NEAR(out[5], 1.0f, 1e-6);
  const std::vector<D3> ref = RefDeform(src, c);
  for (int v = 0; v < 3; ++v)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(out[3 * v + a], ref[v][a], 1e-6);
}

// The original program: each muscle is evaluated on the vertices the earlier ones moved.
TEST(Deformer, SequentialModeAppliesMusclesToMovedVertices) {
  RigSource src = test::MakeGridRig(9, 0.5f);
  MuscleSource a;
  a.name = "a";
  a.kind = MuscleKind::kGeoface;
  a.attachment = {-2.5f, 0.2f, 0.5f};
  a.insertion = {0.5f, 0.0f, 0.0f};
  a.zone_deg = 35;
  a.fall_start = 2;
  a.fall_end = 4.5f;
  MuscleSource b = a;
  b.name = "b";
  b.attachment = {2.5f, -0.3f, 0.4f};
  b.insertion = {-0.5f, 0.2f, 0.0f};
  src.muscles = {a, b};
  Posed p;
  Prepare(src, &p);
  p.deformer.set_mode(DeformMode::kSequential);
  const std::vector<float> c = {1.0f, 0.8f};
  std::vector<float> seq(src.vertices.size() * 3), lin(seq.size());
  ASSERT_TRUE(p.deformer.Deform(c.data(), seq.data()).ok());
  p.deformer.set_mode(DeformMode::kTables);
  ASSERT_TRUE(p.deformer.Deform(c.data(), lin.data()).ok());
  double max_diff = 0;
  for (size_t v = 0; v < src.vertices.size(); ++v) {
    Vec3f x = src.vertices[v];
    for (size_t i = 0; i < 2; ++i) {
      const D3 d = test::RefGeoface(src.muscles[i], x);
      for (int k = 0; k < 3; ++k) x[k] = static_cast<float>(x[k] + c[i] * d[k]);
    }
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(seq[3 * v + k], x[k], 2e-5) << "vertex " << v;
      max_diff = std::max(max_diff, std::fabs(double(seq[3 * v + k]) - lin[3 * v + k]));
    }
  }
  EXPECT_GT(max_diff, 1e-3) << "the overlapping muscles should make the two modes differ";
}

// With one muscle active there is nothing "already moved": sequential equals tables, which
// checks that the sequential mode applies group weights and exclusions the same way.
TEST(Deformer, SequentialWithOneMuscleEqualsTablesIncludingGroups) {
  const RigSource src = test::MakeAllKindsRig();
  Posed p;
  Prepare(src, &p);
  std::vector<float> seq(src.vertices.size() * 3), tab(seq.size());
  for (int i : {0, 1, 2, 3, 5}) {
    std::vector<float> c(src.muscles.size(), 0.0f);
    c[i] = 0.9f;
    p.deformer.set_mode(DeformMode::kSequential);
    ASSERT_TRUE(p.deformer.Deform(c.data(), seq.data()).ok());
    p.deformer.set_mode(DeformMode::kTables);
    ASSERT_TRUE(p.deformer.Deform(c.data(), tab.data()).ok());
    for (size_t k = 0; k < seq.size(); ++k)
      ASSERT_NEAR(seq[k], tab[k], 1e-6) << src.muscles[i].name << " " << k;
  }
}

TEST(Deformer, NormalsAreAreaWeightedUnitVectors) {
  const RigSource src = test::MakeGridRig(5, 1.0f);
  RigSource rig = src;
  MuscleSource m;
  m.name = "lift";
  m.kind = MuscleKind::kRadial;
  m.attachment = {0, 0, 0};
  m.insertion = {0, 0, 1};
  m.radius = 1.5f;
  rig.muscles = {m};
  Posed p;
  Prepare(rig, &p);
  std::vector<float> xyz(25 * 3), n(25 * 3);
  const float zero = 0.0f, one = 1.0f;
  ASSERT_TRUE(p.deformer.Deform(&zero, xyz.data(), n.data()).ok());
  for (int v = 0; v < 25; ++v) {
    EXPECT_NEAR(n[3 * v + 0], 0.0f, 1e-6);
    EXPECT_NEAR(n[3 * v + 2], 1.0f, 1e-6);  // grid triangles wind counter-clockwise seen from +z
  }
  ASSERT_TRUE(p.deformer.Deform(&one, xyz.data(), n.data()).ok());
  // Vertex (1, 0) (index 13): a bump rising towards -x tilts its normal to +x.
  EXPECT_GT(n[3 * 13 + 0], 0.1f);
  EXPECT_NEAR(
      n[3 * 13 + 0] * n[3 * 13 + 0] + n[3 * 13 + 1] * n[3 * 13 + 1] + n[3 * 13 + 2] * n[3 * 13 + 2],
      1.0f, 1e-5);
  // Independent check of vertex 13: the sum of the cross products of its triangles, in double.
  double cr[3] = {0, 0, 0};
  for (const auto& t : rig.triangles) {
    if (t[0] != 13 && t[1] != 13 && t[2] != 13) continue;
    const float* a = &xyz[3 * t[0]];
    const float* b = &xyz[3 * t[1]];
    const float* c = &xyz[3 * t[2]];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                 e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    cr[0] += e1[1] * e2[2] - e1[2] * e2[1];
    cr[1] += e1[2] * e2[0] - e1[0] * e2[2];
    cr[2] += e1[0] * e2[1] - e1[1] * e2[0];
  }
  const double len = std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(n[3 * 13 + k], cr[k] / len, 1e-6);
}

TEST(Deformer, ReportsMisuse) {
  Deformer d;
  float c = 0, out[3];
  EXPECT_EQ(d.Deform(&c, out).code(), StatusCode::kInvalidArgument);
  const RigSource src = test::MakeAllKindsRig();
  Posed p;
  Prepare(src, &p);
  std::vector<float> cs(src.muscles.size(), 0.0f), xyz(src.vertices.size() * 3);
  cs[2] = std::nanf("");
  const Status st = p.deformer.Deform(cs.data(), xyz.data());
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(st.message()).find("radial"), std::string::npos) << st.message();
  unsigned char tiny[8];
  Arena arena(tiny, sizeof tiny);
  Deformer d2;
  EXPECT_EQ(d2.Init(*p.loaded.rig, &arena).code(), StatusCode::kOutOfMemory);
}

TEST(Deformer, TenThousandCallsAllocateNothing) {
  const RigSource src = test::MakeAllKindsRig();
  Posed p;
  Prepare(src, &p);
  std::vector<float> c(src.muscles.size()), xyz(src.vertices.size() * 3), n(xyz.size());
  uint64_t tables = 0, others = 0;
  {
    test::AllocCounter counter;
    for (int it = 0; it < 10000; ++it) {
      for (size_t i = 0; i < c.size(); ++i)
        c[i] = 0.5f + 0.5f * std::sin(0.01f * it + static_cast<float>(i));
      const Status st =
          p.deformer.Deform(c.data(), xyz.data(), (it % 10 == 0) ? n.data() : nullptr);
      if (!st.ok()) ADD_FAILURE() << st.message();
    }
    tables = counter.count();
  }
  {
    test::AllocCounter counter;
    for (DeformMode mode : {DeformMode::kSequential, DeformMode::kDirect}) {
      p.deformer.set_mode(mode);
      for (int it = 0; it < 100; ++it) (void)p.deformer.Deform(c.data(), xyz.data(), n.data());
    }
    others = counter.count();
  }
  EXPECT_EQ(tables, 0u);
  EXPECT_EQ(others, 0u);
}

}  // namespace
}  // namespace myoface
