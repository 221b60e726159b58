// The default face rig (models/default): generator determinism, mesh validity, symmetry,
// feature points, muscle conventions, what each expression moves, and observability.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "myoface/render/rig_observability.h"
#include "myoface/rigc/rig_file.h"
#include "myoface/riggen/default_face.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/deformer.h"

namespace {

using namespace myoface;

const std::string kRigDir = std::string(MYOFACE_SOURCE_DIR) + "/models/default";

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class DefaultRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    loaded_ = new rigc::LoadedRig();
    const Status st = rigc::LoadRigFile(kRigDir + "/rig.json", loaded_);
    ASSERT_TRUE(st.ok()) << st.message();
  }
  static void TearDownTestSuite() {
    delete loaded_;
    loaded_ = nullptr;
  }
  static const Rig& rig() { return *loaded_->rig(); }
  static const RigSource& src() { return loaded_->source(); }

  // Index of the vertex at (-x, y, z): every vertex has an exact mirror image.
  static std::vector<int> MirrorMap() {
    std::map<std::array<float, 3>, int> at;
    const float* x = rig().neutral_xyz();
    for (uint32_t v = 0; v < rig().num_vertices(); ++v)
      at[{x[3 * v], x[3 * v + 1], x[3 * v + 2]}] = v;
    std::vector<int> m(rig().num_vertices(), -1);
    for (uint32_t v = 0; v < rig().num_vertices(); ++v) {
      auto it = at.find({-x[3 * v], x[3 * v + 1], x[3 * v + 2]});
      if (it != at.end()) m[v] = it->second;
    }
    return m;
  }

  static int Landmark(int ibug) {
    for (int k = 0; k < rig().num_feature_points(); ++k) {
      if (rig().feature_point(k).ibug == ibug)
        return static_cast<int>(rig().feature_point(k).vertex);
    }
    return -1;
  }
  static int Fdp(const char* label) {
    for (int k = 0; k < rig().num_feature_points(); ++k) {
      if (std::strcmp(rig().feature_point(k).fdp, label) == 0)
        return static_cast<int>(rig().feature_point(k).vertex);
    }
    return -1;
  }

  // Posed vertices of a named expression.
  static std::vector<float> Pose(const char* expression) {
    const int e = rig().FindExpression(expression);
    EXPECT_GE(e, 0) << expression;
    std::vector<float> c(rig().num_muscles(), 0.0f);
    if (e >= 0)
      c.assign(rig().expression_contractions(e),
               rig().expression_contractions(e) + rig().num_muscles());
    return PoseC(c);
  }
  static std::vector<float> PoseC(const std::vector<float>& c) {
    std::vector<unsigned char> buf(Deformer::ArenaBytes(rig()));
    Arena arena(buf.data(), buf.size());
    Deformer d;
    EXPECT_TRUE(d.Init(rig(), &arena).ok());
    std::vector<float> out(static_cast<size_t>(rig().num_vertices()) * 3);
    EXPECT_TRUE(d.Deform(c.data(), out.data()).ok());
    return out;
  }
  // Displacement of vertex v (axis a) between neutral and `posed`.
  static double Move(const std::vector<float>& posed, int v, int a) {
    return posed[3 * v + a] - rig().neutral_xyz()[3 * v + a];
  }
  static double Disp(const std::vector<float>& posed, int v) {
    double s = 0;
    for (int a = 0; a < 3; ++a) s += Move(posed, v, a) * Move(posed, v, a);
    return std::sqrt(s);
  }
  static double Dist(const std::vector<float>& p, int a, int b) {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += (p[3 * a + k] - p[3 * b + k]) * (p[3 * a + k] - p[3 * b + k]);
    return std::sqrt(s);
  }

  static rigc::LoadedRig* loaded_;
};
rigc::LoadedRig* DefaultRig::loaded_ = nullptr;

TEST(DefaultRigGenerator, RegeneratingGivesByteIdenticalFiles) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("myoface_riggen_" + std::to_string(::getpid()));
  const Status st = riggen::WriteDefaultFace({}, dir.string());
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(ReadText((dir / "face.obj").string()) == ReadText(kRigDir + "/face.obj"))
      << "models/default/face.obj is stale: run `myoface generate-rig -o models/default`";
  EXPECT_TRUE(ReadText((dir / "rig.json").string()) == ReadText(kRigDir + "/rig.json"))
      << "models/default/rig.json is stale: run `myoface generate-rig -o models/default`";
  std::filesystem::remove_all(dir);
}

TEST(DefaultRigGenerator, RejectsAnEvenColumnCount) {
  riggen::DefaultFaceParams p;
  p.columns = 54;
  RigSource out;
  const Status st = riggen::GenerateDefaultFace(p, &out);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "columns"), nullptr) << st.message();
}

TEST_F(DefaultRig, SizeAndUnits) {
  EXPECT_STREQ(rig().name(), "default");
  EXPECT_STREQ(rig().units(), "mm");
  EXPECT_GE(rig().num_vertices(), 1500u);
  EXPECT_LE(rig().num_vertices(), 4000u);
  EXPECT_GE(rig().num_muscles(), 26);
  EXPECT_LE(rig().num_muscles(), 34);
}

TEST_F(DefaultRig, MeshHasNoNanAndNoDegenerateTriangles) {
  const float* x = rig().neutral_xyz();
  for (uint32_t i = 0; i < rig().num_vertices() * 3; ++i) ASSERT_TRUE(std::isfinite(x[i])) << i;
  const uint32_t* t = rig().triangles();
  double min_area = 1e30;
  for (uint32_t i = 0; i < rig().num_triangles(); ++i) {
    const float* a = x + 3 * t[3 * i];
    const float* b = x + 3 * t[3 * i + 1];
    const float* c = x + 3 * t[3 * i + 2];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    min_area = std::min(min_area, 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
  }
  EXPECT_GT(min_area, 0.01) << "smallest triangle area (mm^2)";
}

TEST_F(DefaultRig, ConsistentWindingAndManifoldEdges) {
  // Each directed edge at most once (consistent orientation) and each undirected edge on
  // at most two triangles (manifold); the closed eyeballs have no boundary at all.
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  const uint32_t* t = rig().triangles();
  for (uint32_t i = 0; i < rig().num_triangles(); ++i) {
    for (int k = 0; k < 3; ++k) ++directed[{t[3 * i + k], t[3 * i + (k + 1) % 3]}];
  }
  int boundary = 0;
  for (const auto& [e, n] : directed) {
    ASSERT_EQ(n, 1) << "edge " << e.first << "-" << e.second << " used " << n
                    << " times in one direction";
    if (!directed.count({e.second, e.first})) ++boundary;
  }
  EXPECT_GT(boundary, 0);  // the face mask is open (edges, eye and mouth openings)
  // The front of the face faces the viewer (+z): the triangle under the nose tip.
  const float* x = rig().neutral_xyz();
  int front = 0, back = 0;
  for (uint32_t i = 0; i < rig().num_triangles(); ++i) {
    const float* a = x + 3 * t[3 * i];
    if (std::fabs(a[0]) > 20 || a[1] < -60 || a[1] > 80) continue;
    const float* b = x + 3 * t[3 * i + 1];
    const float* c = x + 3 * t[3 * i + 2];
    const double nz = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    (nz > 0 ? front : back) += 1;
  }
  EXPECT_GT(front, 20 * back) << front << " front-facing vs " << back
                              << " back-facing in the centre";
}

TEST_F(DefaultRig, IsMirrorSymmetric) {
  const std::vector<int> m = MirrorMap();
  for (uint32_t v = 0; v < rig().num_vertices(); ++v)
    ASSERT_GE(m[v], 0) << "vertex " << v << " has no mirror image";
  // Triangles map to triangles (with reversed orientation).
  std::set<std::array<uint32_t, 3>> tris;
  auto canon = [](std::array<uint32_t, 3> a) {
    std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
    return a;
  };
  const uint32_t* t = rig().triangles();
  for (uint32_t i = 0; i < rig().num_triangles(); ++i)
    tris.insert(canon({t[3 * i], t[3 * i + 1], t[3 * i + 2]}));
  for (uint32_t i = 0; i < rig().num_triangles(); ++i) {
    const std::array<uint32_t, 3> mt = {uint32_t(m[t[3 * i]]), uint32_t(m[t[3 * i + 2]]),
                                        uint32_t(m[t[3 * i + 1]])};
    ASSERT_TRUE(tris.count(canon(mt))) << "triangle " << i << " has no mirror image";
  }
}

TEST_F(DefaultRig, MirroredMusclesMirrorEachOther) {
  const std::vector<int> m = MirrorMap();
  int pairs = 0;
  for (int i = 0; i < rig().num_muscles(); ++i) {
    const RigMuscle& a = rig().muscle(i);
    const std::string name = a.name;
    if (name.size() < 2 || name.substr(name.size() - 2) != "_L") continue;
    ASSERT_GE(a.mirror, 0) << name << " has no mirror_of";
    const RigMuscle& b = rig().muscle(a.mirror);
    EXPECT_EQ(std::string(b.name), name.substr(0, name.size() - 2) + "_R");
    EXPECT_EQ(a.range_lo, b.range_lo);
    EXPECT_EQ(a.range_hi, b.range_hi);
    ++pairs;
    if (a.params.kind == MuscleKind::kRotation) {
      uint32_t na = 0, nb = 0;
      const VertexWeight* wa = rig().rotation_weights(i, &na);
      const VertexWeight* wb = rig().rotation_weights(a.mirror, &nb);
      ASSERT_EQ(na, nb) << name;
      std::map<uint32_t, float> bw;
      for (uint32_t k = 0; k < nb; ++k) bw[wb[k].vertex] = wb[k].weight;
      for (uint32_t k = 0; k < na; ++k) ASSERT_EQ(bw.at(m[wa[k].vertex]), wa[k].weight) << name;
      EXPECT_EQ(a.params.pivot[0], -b.params.pivot[0]) << name;
      continue;
    }
    uint32_t na = 0, nb = 0;
    const InfluenceEntry* ea = rig().influence(i, &na);
    const InfluenceEntry* eb = rig().influence(a.mirror, &nb);
    ASSERT_EQ(na, nb) << name;
    ASSERT_GT(na, 0u) << name << " moves nothing";
    std::map<uint32_t, const InfluenceEntry*> bt;
    for (uint32_t k = 0; k < nb; ++k) bt[eb[k].vertex] = &eb[k];
    for (uint32_t k = 0; k < na; ++k) {
      const InfluenceEntry* e = bt.at(m[ea[k].vertex]);
      EXPECT_NEAR(e->d[0], -ea[k].d[0], 1e-5) << name << " vertex " << ea[k].vertex;
      EXPECT_NEAR(e->d[1], ea[k].d[1], 1e-5) << name;
      EXPECT_NEAR(e->d[2], ea[k].d[2], 1e-5) << name;
    }
  }
  EXPECT_GE(pairs, 13);
}

TEST_F(DefaultRig, MuscleConventionsTheSolverBindingRelies) {
  int blink_l = rig().FindMuscle("blink_L"), blink_r = rig().FindMuscle("blink_R");
  ASSERT_GE(blink_l, 0);
  ASSERT_GE(blink_r, 0);
  for (int b : {blink_l, blink_r}) {
    EXPECT_EQ(rig().muscle(b).params.kind, MuscleKind::kRotation);
    EXPECT_EQ(rig().muscle(b).aus[0], 45);
  }
  int eye_closers = 0;
  for (int i = 0; i < rig().num_muscles(); ++i) {
    const std::string n = rig().muscle(i).name;
    if (n.find("blink") != std::string::npos || n.find("palpebral") != std::string::npos)
      ++eye_closers;
  }
  EXPECT_EQ(eye_closers, 2) << "exactly one eye-closing muscle per side";
  const int jaw = rig().FindMuscle("jaw");
  ASSERT_GE(jaw, 0);
  EXPECT_EQ(rig().muscle(jaw).params.kind, MuscleKind::kRotation);
  EXPECT_EQ(rig().muscle(jaw).aus[0], 26);
  const int oo = rig().FindMuscle("orbicularis_oris");
  ASSERT_GE(oo, 0);
  EXPECT_EQ(rig().muscle(oo).params.kind, MuscleKind::kSphincter);
  // The action units the issue lists are all produced by some muscle.
  std::set<int> aus;
  for (int i = 0; i < rig().num_muscles(); ++i) {
    for (uint32_t k = 0; k < rig().muscle(i).num_aus; ++k) aus.insert(rig().muscle(i).aus[k]);
  }
  for (int au : {1, 2, 4, 6, 7, 9, 10, 12, 14, 15, 16, 17, 18, 20, 23, 26, 27, 45}) {
    EXPECT_TRUE(aus.count(au)) << "AU" << au;
  }
}

TEST_F(DefaultRig, AllIbugLandmarksAndFdpPoints) {
  std::vector<int> seen(68, 0);
  for (int k = 0; k < rig().num_feature_points(); ++k) {
    const RigFeaturePoint& f = rig().feature_point(k);
    ASSERT_LT(f.vertex, rig().num_vertices()) << f.name;
    if (f.ibug >= 0) {
      ASSERT_LT(f.ibug, 68);
      ++seen[f.ibug];
    }
  }
  for (int i = 0; i < 68; ++i) EXPECT_EQ(seen[i], 1) << "iBUG " << i;
  for (const char* fdp : {"3.1", "3.3", "3.5", "3.6", "9.15", "2.2", "8.3", "8.4", "2.1"}) {
    EXPECT_GE(Fdp(fdp), 0) << "FDP " << fdp;
  }
  // dlib's layout: the subject's right (image left, x < 0) comes first.
  const float* x = rig().neutral_xyz();
  auto X = [&](int i) { return x[3 * Landmark(i)]; };
  auto Y = [&](int i) { return x[3 * Landmark(i) + 1]; };
  for (int i = 0; i < 16; ++i) EXPECT_LT(X(i), X(i + 1)) << "jaw " << i;
  for (int i = 0; i <= 16; ++i) EXPECT_GE(Y(i), Y(8)) << "chin 8 is lowest";
  for (int i = 17; i <= 21; ++i) EXPECT_LT(X(i), 0) << i;
  for (int i = 36; i <= 41; ++i) EXPECT_LT(X(i), 0) << i;
  for (int i = 42; i <= 47; ++i) EXPECT_GT(X(i), 0) << i;
  EXPECT_LT(X(48), X(54));
  EXPECT_GT(Y(37), Y(41));  // upper lid above lower lid
  EXPECT_GT(Y(51), Y(57));  // upper lip above lower lip
  EXPECT_GT(Y(62), Y(66));  // inner lips parted slightly at neutral
  EXPECT_GT(Y(27), Y(30));  // nose bridge runs down to the tip
  // Mirror pairs map to mirror vertices.
  const std::vector<int> m = MirrorMap();
  const int pairs[][2] = {{0, 16},  {4, 12},  {17, 26}, {21, 22}, {31, 35}, {36, 45}, {37, 44},
                          {39, 42}, {41, 46}, {48, 54}, {50, 52}, {60, 64}, {61, 63}, {67, 65}};
  for (const auto& p : pairs) EXPECT_EQ(m[Landmark(p[0])], Landmark(p[1])) << p[0] << "/" << p[1];
  for (int i : {8, 27, 30, 33, 51, 57, 62, 66})
    EXPECT_EQ(m[Landmark(i)], Landmark(i)) << i << " on the midline";
}

TEST_F(DefaultRig, NeutralMovesNothing) {
  const std::vector<float> p = Pose("neutral");
  for (uint32_t i = 0; i < rig().num_vertices() * 3; ++i) ASSERT_EQ(p[i], rig().neutral_xyz()[i]);
}

TEST_F(DefaultRig, HappinessRaisesTheMouthCornersOnly) {
  const std::vector<float> p = Pose("happiness");
  for (int corner : {48, 54, 60, 64}) EXPECT_GT(Move(p, Landmark(corner), 1), 2.0) << corner;
  EXPECT_LT(Move(p, Landmark(48), 0), -1.0);  // and outwards
  EXPECT_GT(Move(p, Landmark(54), 0), 1.0);
  for (int still : {19, 24, 27, 30, 8}) EXPECT_LT(Disp(p, Landmark(still)), 0.2) << still;
  for (int v = 0; v < static_cast<int>(rig().num_vertices()); ++v) {
    if (rig().neutral_xyz()[3 * v + 1] > 60) {
      ASSERT_EQ(Move(p, v, 1), 0.0) << "forehead vertex " << v;
    }
  }
}

TEST_F(DefaultRig, SurpriseRaisesTheBrowsAndOpensTheJaw) {
  const std::vector<float> p = Pose("surprise");
  for (int b = 18; b <= 25; ++b) EXPECT_GT(Move(p, Landmark(b), 1), 2.0) << "brow " << b;
  for (int b : {17, 26}) EXPECT_GT(Move(p, Landmark(b), 1), 0.8) << "outer brow " << b;
  EXPECT_LT(Move(p, Landmark(8), 1), -6.0) << "chin";
  EXPECT_LT(Move(p, Landmark(66), 1), -8.0) << "lower lip";
  EXPECT_LT(std::fabs(Move(p, Landmark(62), 1)), 0.5) << "upper lip stays";
  EXPECT_GT(Move(p, Landmark(37), 1), 1.0) << "upper lid raised (AU5)";
}

TEST_F(DefaultRig, BlinkClosesTheUpperLidOntoTheLowerLid) {
  const std::vector<float> n(rig().neutral_xyz(), rig().neutral_xyz() + rig().num_vertices() * 3);
  const std::vector<float> p = Pose("blink");
  const std::pair<int, int> lids[] = {{Landmark(37), Landmark(41)}, {Landmark(38), Landmark(40)},
                                      {Landmark(43), Landmark(47)}, {Landmark(44), Landmark(46)},
                                      {Fdp("3.1"), Fdp("3.3")},     {Fdp("3.2"), Fdp("3.4")}};
  for (const auto& [up, lo] : lids) {
    EXPECT_GT(Dist(n, up, lo), 5.0) << "open at neutral";
    EXPECT_LT(Dist(p, up, lo), 0.1) << "closed by blink: " << up << " onto " << lo;
    EXPECT_LT(std::fabs(Move(p, lo, 1)), 1e-6) << "the lower lid does not move";
  }
  for (int still : {19, 24, 30, 51, 57}) EXPECT_EQ(Move(p, Landmark(still), 1), 0.0) << still;
}

TEST_F(DefaultRig, JawOpenMovesTheLowerLipNotTheUpperLip) {
  const std::vector<float> p = Pose("jaw_open");
  for (int up : {50, 51, 52, 61, 62, 63})
    EXPECT_LT(std::fabs(Move(p, Landmark(up), 1)), 0.05) << up;
  for (int lo : {56, 57, 58, 65, 66, 67}) EXPECT_LT(Move(p, Landmark(lo), 1), -10.0) << lo;
  EXPECT_LT(Move(p, Landmark(8), 1), -8.0) << "chin";
  EXPECT_EQ(Move(p, Landmark(30), 1), 0.0);
}

TEST_F(DefaultRig, SadnessAngerFearDisgustMoveTheirFeatures) {
  {
    const std::vector<float> p = Pose("sadness");
    EXPECT_GT(Move(p, Landmark(21), 1), 1.0) << "inner brow up (AU1)";
    EXPECT_LT(Move(p, Landmark(48), 1), -1.5) << "mouth corner down (AU15)";
    EXPECT_LT(Move(p, Landmark(54), 1), -1.5);
  }
  {
    const std::vector<float> p = Pose("anger");
    EXPECT_LT(Move(p, Landmark(21), 1), -1.0) << "inner brow down (AU4)";
    EXPECT_GT(Move(p, Landmark(21), 0), 1.0) << "and towards the midline";
    EXPECT_GT(Move(p, Landmark(41), 1), 0.5) << "lower lid raised (AU7)";
  }
  {
    const std::vector<float> p = Pose("fear");
    EXPECT_GT(Move(p, Landmark(21), 1), 1.0);
    EXPECT_LT(Move(p, Landmark(48), 0), -1.0) << "lips stretched (AU20)";
    EXPECT_LT(Move(p, Landmark(66), 1), -3.0) << "jaw drop (AU26)";
  }
  {
    const std::vector<float> p = Pose("disgust");
    EXPECT_GT(Move(p, Landmark(31), 1), 1.5) << "nose wrinkled (AU9)";
    EXPECT_LT(Move(p, Landmark(57), 1), -1.5) << "lower lip down (AU16)";
    EXPECT_LT(Move(p, Landmark(48), 1), -1.0) << "corners down (AU15)";
  }
}

TEST_F(DefaultRig, RigidPointsStayPutInEveryExpression) {
  for (int e = 0; e < rig().num_expressions(); ++e) {
    const std::vector<float> p = Pose(rig().expression(e).name);
    for (int k = 0; k < rig().num_feature_points(); ++k) {
      const RigFeaturePoint& f = rig().feature_point(k);
      if (!f.rigid) continue;
      double d = 0;
      for (int a = 0; a < 3; ++a) d += Move(p, f.vertex, a) * Move(p, f.vertex, a);
      EXPECT_LT(std::sqrt(d), 0.5) << f.name << " in " << rig().expression(e).name;
    }
  }
}

TEST_F(DefaultRig, FeatureMatrixHasFullColumnRank) {
  render::ObservabilityReport rep;
  const Status st = render::ComputeObservability(rig(), &rep);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(rep.rows, 136);
  EXPECT_EQ(rep.rank, rig().num_muscles());
  // Guard rail for regressions in the design (docs/muscles.md reports the figure).
  EXPECT_LT(rep.condition, 1000.0);
  for (const auto& m : rep.per_muscle) EXPECT_GT(m.unique_norm, 0.1) << m.name;
}

}  // namespace
