// Compiled round trip: rig JSON -> .myo file -> LoadRigFile gives the same rig and the
// same tables as the in-memory path; writing a RigSource back to JSON changes nothing the
// compiler sees; the embedded default rig is exactly its source JSON compiled; and
// LoadRigFile reports bad files by name.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/rigc/rig_file.h"
#include "myoface/rigc/rig_json.h"
#include "myoface/rigc/waters_import.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/rig_compiler.h"

namespace myoface::rigc {
namespace {

namespace fs = std::filesystem;

const std::string kTestRig = std::string(MYOFACE_SOURCE_DIR) + "/models/test/rig.json";

class RigRoundTrip : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("myoface_roundtrip_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::vector<uint8_t> Compile(const RigSource& src) {
  std::vector<uint8_t> blob;
  Status st = CompileRig(src, &blob);
  EXPECT_TRUE(st.ok()) << st.message();
  return blob;
}

// Field-by-field equality of two loaded rigs, tables included.
void ExpectSameTables(const Rig& a, const Rig& b) {
  EXPECT_STREQ(a.name(), b.name());
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  EXPECT_EQ(0, std::memcmp(a.neutral_xyz(), b.neutral_xyz(), 12u * a.num_vertices()));
  ASSERT_EQ(a.num_triangles(), b.num_triangles());
  EXPECT_EQ(0, std::memcmp(a.triangles(), b.triangles(), 12u * a.num_triangles()));
  ASSERT_EQ(a.num_muscles(), b.num_muscles());
  for (int i = 0; i < a.num_muscles(); ++i) {
    EXPECT_STREQ(a.muscle(i).name, b.muscle(i).name);
    uint32_t na = 0, nb = 0;
    const InfluenceEntry* ta = a.influence(i, &na);
    const InfluenceEntry* tb = b.influence(i, &nb);
    ASSERT_EQ(na, nb) << a.muscle(i).name;
    for (uint32_t k = 0; k < na; ++k) {
      EXPECT_EQ(ta[k].vertex, tb[k].vertex);
      for (int c = 0; c < 3; ++c) EXPECT_EQ(ta[k].d[c], tb[k].d[c]);
    }
    const VertexWeight* ra = a.rotation_weights(i, &na);
    const VertexWeight* rb = b.rotation_weights(i, &nb);
    ASSERT_EQ(na, nb) << a.muscle(i).name;
    for (uint32_t k = 0; k < na; ++k) {
      EXPECT_EQ(ra[k].vertex, rb[k].vertex);
      EXPECT_EQ(ra[k].weight, rb[k].weight);
    }
  }
  ASSERT_EQ(a.num_feature_points(), b.num_feature_points());
  for (int k = 0; k < a.num_feature_points(); ++k) {
    EXPECT_STREQ(a.feature_point(k).name, b.feature_point(k).name);
    EXPECT_EQ(a.feature_point(k).vertex, b.feature_point(k).vertex);
  }
  ASSERT_EQ(a.num_expressions(), b.num_expressions());
  for (int e = 0; e < a.num_expressions(); ++e) {
    EXPECT_STREQ(a.expression(e).name, b.expression(e).name);
    EXPECT_EQ(0, std::memcmp(a.expression_contractions(e), b.expression_contractions(e),
                             sizeof(float) * a.num_muscles()));
  }
}

TEST_F(RigRoundTrip, JsonToMyoFileToLoadGivesIdenticalTables) {
  LoadedRig from_json;
  Status st = LoadRigFile(kTestRig, &from_json);
  ASSERT_TRUE(st.ok()) << st.message();
  const std::string myo = (dir_ / "rig.myo").string();
  ASSERT_TRUE(WriteFileBytes(myo, from_json.blob().data(), from_json.blob().size()).ok());
  LoadedRig from_myo;
  st = LoadRigFile(myo, &from_myo);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(from_json.blob(), from_myo.blob());
  ExpectSameTables(*from_json.rig(), *from_myo.rig());
}

TEST_F(RigRoundTrip, TestRigExercisesEveryMuscleKind) {
  LoadedRig loaded;
  ASSERT_TRUE(LoadRigFile(kTestRig, &loaded).ok());
  const Rig& rig = *loaded.rig();
  bool seen[5] = {false, false, false, false, false};
  for (int i = 0; i < rig.num_muscles(); ++i) {
    const MuscleKind kind = rig.muscle(i).params.kind;
    seen[static_cast<int>(kind)] = true;
    uint32_t n = 0;
    if (kind == MuscleKind::kRotation)
      rig.rotation_weights(i, &n);
    else
      rig.influence(i, &n);
    EXPECT_GT(n, 0u) << rig.muscle(i).name << " moves no vertex of the test mesh";
  }
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(seen[k]) << "kind " << MuscleKindName(MuscleKind(k));
  EXPECT_GT(rig.num_feature_points(), 0);
  EXPECT_GE(rig.FindExpression("neutral"), 0);
  EXPECT_GE(rig.FindExpression("happiness"), 0);
}

TEST_F(RigRoundTrip, WrittenJsonCompilesToTheSameBlob) {
  RigSource src;
  ASSERT_TRUE(LoadRigJson(kTestRig, &src).ok());
  const std::vector<uint8_t> original = Compile(src);
  for (bool with_obj : {false, true}) {
    const std::string json = (dir_ / "copy.json").string();
    RigJsonMesh mesh;
    if (with_obj) mesh.obj_path = (dir_ / "copy.obj").string();
    ASSERT_TRUE(WriteRigJson(src, json, mesh).ok());
    RigSource back;
    Status st = LoadRigJson(json, &back);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(Compile(back), original) << (with_obj ? "OBJ mesh" : "inline mesh");
  }
}

TEST_F(RigRoundTrip, WatersImportWrittenAsJsonCompilesToTheSameBlob) {
  if (!fs::exists(fs::path(MYOFACE_WATERS_DIR) / "faceline.dat"))
    GTEST_SKIP() << "Parke-Waters reference data not found in " MYOFACE_WATERS_DIR;
  RigSource src;
  ASSERT_TRUE(ImportWaters(MYOFACE_WATERS_DIR, &src).ok());
  const std::string json = (dir_ / "waters.json").string();
  ASSERT_TRUE(WriteRigJson(src, json).ok());
  RigSource back;
  Status st = LoadRigJson(json, &back);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(Compile(back), Compile(src));
}

TEST(DefaultRig, IsItsSourceJsonCompiled) {
  size_t size = 0;
  const uint8_t* blob = DefaultRigBlob(&size);
  ASSERT_NE(blob, nullptr);
  ASSERT_GT(size, 0u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(blob) % 64, 0u);
  const std::string source = std::string(MYOFACE_SOURCE_DIR) + "/" + DefaultRigSourceName();
  RigSource src;
  Status st = LoadRigJson(source, &src);
  ASSERT_TRUE(st.ok()) << st.message();
  const std::vector<uint8_t> compiled = Compile(src);
#ifndef MYOFACE_TEST_CROSS_BUILD
  // Natively the build's rigc and this test run the same code on the same libm: bytes.
  EXPECT_EQ(std::vector<uint8_t>(blob, blob + size), compiled)
      << "the embedded rig is stale or differs from " << DefaultRigSourceName();
#endif
  LoadedRig loaded, fresh;
  st = LoadRigBlob(std::vector<uint8_t>(blob, blob + size), "default", &loaded);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(loaded.rig()->name(), src.name);
  EXPECT_EQ(loaded.rig()->num_vertices(), src.vertices.size());
  // Everywhere (also when cross-built, where the embedded blob came from the build
  // machine): the same structure exactly and the same numbers to float rounding.
  ASSERT_TRUE(LoadRigBlob(compiled, "fresh", &fresh).ok());
  const Rig& a = *loaded.rig();
  const Rig& b = *fresh.rig();
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  ASSERT_EQ(a.num_triangles(), b.num_triangles());
  ASSERT_EQ(a.num_muscles(), b.num_muscles());
  ASSERT_EQ(a.num_feature_points(), b.num_feature_points());
  ASSERT_EQ(a.num_expressions(), b.num_expressions());
  EXPECT_EQ(0, std::memcmp(a.triangles(), b.triangles(), 3 * sizeof(uint32_t) * a.num_triangles()));
  for (uint32_t i = 0; i < 3 * a.num_vertices(); ++i)
    ASSERT_NEAR(a.neutral_xyz()[i], b.neutral_xyz()[i], 1e-4f) << "coordinate " << i;
  for (int m = 0; m < a.num_muscles(); ++m) {
    uint32_t na = 0, nb = 0;
    const InfluenceEntry* ea = a.influence(m, &na);
    const InfluenceEntry* eb = b.influence(m, &nb);
    ASSERT_EQ(na, nb) << "muscle " << m;
    for (uint32_t k = 0; k < na; ++k) {
      ASSERT_EQ(ea[k].vertex, eb[k].vertex) << "muscle " << m;
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(ea[k].d[c], eb[k].d[c], 1e-5f) << "muscle " << m;
    }
  }
}

TEST_F(RigRoundTrip, BadFilesAreReportedByName) {
  LoadedRig loaded;
  Status st = LoadRigFile((dir_ / "missing.myo").string(), &loaded);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(std::string(st.message()).find("missing.myo"), std::string::npos) << st.message();
  EXPECT_EQ(loaded.rig(), nullptr);

  // A .myo with one byte flipped in the middle: the loader's checks (CRC) reject it.
  LoadedRig good;
  ASSERT_TRUE(LoadRigFile(kTestRig, &good).ok());
  std::vector<uint8_t> bytes = good.blob();
  bytes[bytes.size() / 2] ^= 0x5a;
  const std::string corrupt = (dir_ / "corrupt.myo").string();
  ASSERT_TRUE(WriteFileBytes(corrupt, bytes.data(), bytes.size()).ok());
  st = LoadRigFile(corrupt, &loaded);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("corrupt.myo"), std::string::npos) << st.message();
  EXPECT_EQ(loaded.rig(), nullptr);

  // A JSON rig whose file name has no .json extension is recognised by content.
  RigSource src;
  ASSERT_TRUE(LoadRigJson(kTestRig, &src).ok());
  const std::string noext = (dir_ / "rig_source").string();
  ASSERT_TRUE(WriteRigJson(src, noext).ok());
  st = LoadRigFile(noext, &loaded);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(loaded.blob(), good.blob());
  EXPECT_EQ(loaded.source().name, src.name);
}

}  // namespace
}  // namespace myoface::rigc
