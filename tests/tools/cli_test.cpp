// The `myoface` subcommands compile, import-waters and deform, run as the built
// executable (MYOFACE_CLI): exit codes, messages, and the files they write checked with
// the library readers.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "myoface/rigc/obj_mesh.h"
#include "myoface/rigc/rig_file.h"
#include "myoface/rigc/rig_json.h"
#include "myoface/runtime/rig_compiler.h"

namespace myoface::rigc {
namespace {

namespace fs = std::filesystem;

const std::string kTestRig = std::string(MYOFACE_SOURCE_DIR) + "/models/test/rig.json";

bool HaveWaters() { return fs::exists(fs::path(MYOFACE_WATERS_DIR) / "faceline.dat"); }

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CliRun Myoface(const std::vector<std::string>& args) {
  std::string cmd = Quote(MYOFACE_CLI);
  for (const auto& a : args) cmd += " " + Quote(a);
  cmd += " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n = 0;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("myoface_cli_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

struct Mesh {
  std::vector<Vec3f> v;
  std::vector<std::array<uint32_t, 3>> t;
};

Mesh ReadObj(const std::string& path) {
  Mesh m;
  Status st = ReadObjMesh(path, &m.v, &m.t);
  EXPECT_TRUE(st.ok()) << st.message();
  return m;
}

TEST_F(Cli, HelpOfEachSubcommand) {
  for (const char* cmd : {"compile", "import-waters", "deform"}) {
    CliRun r = Myoface({cmd, "--help"});
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.output.find("--output"), std::string::npos) << cmd << ":\n" << r.output;
  }
  CliRun r = Myoface({"deform", "--help"});
  for (const char* opt : {"--rig", "--contractions", "--expression", "--sequential"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

TEST_F(Cli, CompileWritesTheCompiledRig) {
  CliRun r = Myoface({"compile", kTestRig, "-o", Path("rig.myo")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  RigSource src;
  ASSERT_TRUE(LoadRigJson(kTestRig, &src).ok());
  std::vector<uint8_t> expected;
  ASSERT_TRUE(CompileRig(src, &expected).ok());
  std::vector<uint8_t> written;
  ASSERT_TRUE(ReadFileBytes(Path("rig.myo"), &written).ok());
  EXPECT_EQ(written, expected);
  LoadedRig loaded;
  EXPECT_TRUE(LoadRigFile(Path("rig.myo"), &loaded).ok());
}

TEST_F(Cli, CompileErrors) {
  CliRun usage = Myoface({"compile", kTestRig});  // no -o
  EXPECT_EQ(usage.exit_code, 2) << usage.output;
  std::ofstream(Path("bad.json")) << R"({"format": "myoface-rig", "version": 3})";
  CliRun bad = Myoface({"compile", Path("bad.json"), "-o", Path("bad.myo")});
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("bad.json"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("/version"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(Path("bad.myo")));
}

TEST_F(Cli, ImportWatersWritesALoadableRig) {
  if (!HaveWaters()) GTEST_SKIP() << "Parke-Waters data not found in " MYOFACE_WATERS_DIR;
  CliRun r = Myoface({"import-waters", MYOFACE_WATERS_DIR, "-o", Path("waters.json")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  RigSource rig;
  Status st = LoadRigJson(Path("waters.json"), &rig);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(rig.vertices.size(), 478u);
  EXPECT_EQ(rig.triangles.size(), 876u);
  EXPECT_EQ(rig.muscles.size(), 18u);
  EXPECT_EQ(rig.expressions.size(), 6u);

  r = Myoface(
      {"import-waters", MYOFACE_WATERS_DIR, "-o", Path("w2.json"), "--obj", Path("w2.obj")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadObj(Path("w2.obj")).v.size(), 478u);
  RigSource rig2;
  ASSERT_TRUE(LoadRigJson(Path("w2.json"), &rig2).ok());
  EXPECT_EQ(rig2.vertices, rig.vertices);
}

TEST_F(Cli, ImportWatersReportsBrokenFileAndLine) {
  if (!HaveWaters()) GTEST_SKIP() << "Parke-Waters data not found in " MYOFACE_WATERS_DIR;
  const fs::path broken = dir_ / "broken";
  fs::create_directories(broken);
  for (const char* f : {"faceline.dat", "index.dat", "muscle.dat", "expression-macros.dat"})
    fs::copy_file(fs::path(MYOFACE_WATERS_DIR) / f, broken / f);
  std::vector<std::string> lines;
  {
    std::ifstream in(broken / "index.dat");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  lines[3] = "1 2 3 x";  // line 4
  {
    std::ofstream out(broken / "index.dat", std::ios::trunc);
    for (const auto& l : lines) out << l << "\n";
  }
  CliRun r = Myoface({"import-waters", broken.string(), "-o", Path("w.json")});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("index.dat:4:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Path("w.json")));
}

TEST_F(Cli, DeformDefaultRigExpressionMovesOnlyItsMuscles) {
  CliRun r = Myoface({"deform", "--expression", "happiness", "-o", Path("happy.obj")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The default rig, as the executable sees it.
  CliRun list = Myoface({"deform", "--list"});
  ASSERT_EQ(list.exit_code, 0) << list.output;
  EXPECT_NE(list.output.find("happiness"), std::string::npos) << list.output;
  // Compare with the neutral pose written by the same command.
  r = Myoface({"deform", "-o", Path("neutral.obj")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Mesh happy = ReadObj(Path("happy.obj")), neutral = ReadObj(Path("neutral.obj"));
  ASSERT_EQ(happy.v.size(), neutral.v.size());
  EXPECT_EQ(happy.t, neutral.t);
  size_t moved = 0;
  for (size_t i = 0; i < happy.v.size(); ++i) moved += happy.v[i] != neutral.v[i];
  EXPECT_GT(moved, 0u);
  EXPECT_LT(moved, happy.v.size()) << "an expression moves part of the face, not all of it";
}

TEST_F(Cli, DeformTestRigWithContractions) {
  LoadedRig loaded;
  ASSERT_TRUE(LoadRigFile(kTestRig, &loaded).ok());
  const Rig& rig = *loaded.rig();
  CliRun r = Myoface({"deform", "--rig", kTestRig, "--contractions", "zygomatic_major_L=0.7", "-o",
                      Path("zyg.obj")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Mesh m = ReadObj(Path("zyg.obj"));
  ASSERT_EQ(m.v.size(), rig.num_vertices());
  // Exactly the vertices of that muscle's influence table move, by 0.7 * D.
  const int zyg = rig.FindMuscle("zygomatic_major_L");
  ASSERT_GE(zyg, 0);
  uint32_t n = 0;
  const InfluenceEntry* e = rig.influence(zyg, &n);
  std::set<uint32_t> in_table;
  for (uint32_t k = 0; k < n; ++k) {
    in_table.insert(e[k].vertex);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(m.v[e[k].vertex][a], rig.neutral_xyz()[3 * e[k].vertex + a] + 0.7f * e[k].d[a],
                  1e-5);
  }
  for (uint32_t v = 0; v < rig.num_vertices(); ++v) {
    if (in_table.count(v)) continue;
    for (int a = 0; a < 3; ++a) EXPECT_EQ(m.v[v][a], rig.neutral_xyz()[3 * v + a]) << v;
  }

  // The same from a compiled .myo.
  ASSERT_EQ(Myoface({"compile", kTestRig, "-o", Path("rig.myo")}).exit_code, 0);
  r = Myoface({"deform", "--rig", Path("rig.myo"), "--contractions", "zygomatic_major_L=0.7", "-o",
               Path("zyg2.obj")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadObj(Path("zyg2.obj")).v, m.v);
}

TEST_F(Cli, DeformWatersSequentialDiffersFromLinear) {
  if (!HaveWaters()) GTEST_SKIP() << "Parke-Waters data not found in " MYOFACE_WATERS_DIR;
  ASSERT_EQ(Myoface({"import-waters", MYOFACE_WATERS_DIR, "-o", Path("waters.json")}).exit_code, 0);
  CliRun lin = Myoface(
      {"deform", "--rig", Path("waters.json"), "--expression", "Sadness", "-o", Path("lin.obj")});
  ASSERT_EQ(lin.exit_code, 0) << lin.output;
  CliRun seq = Myoface({"deform", "--rig", Path("waters.json"), "--expression", "Sadness",
                        "--sequential", "-o", Path("seq.obj")});
  ASSERT_EQ(seq.exit_code, 0) << seq.output;
  const Mesh a = ReadObj(Path("lin.obj")), b = ReadObj(Path("seq.obj"));
  ASSERT_EQ(a.v.size(), 478u);
  ASSERT_EQ(b.v.size(), 478u);
  double gap = 0;
  for (size_t i = 0; i < a.v.size(); ++i) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(double(a.v[i][k]) - b.v[i][k], 2);
    gap = std::max(gap, std::sqrt(d2));
  }
  // The reference README: the two models differ by up to 0.65 units on Sadness.
  EXPECT_NEAR(gap, 0.65, 0.01);
}

TEST_F(Cli, DeformUsageErrors) {
  CliRun r = Myoface({"deform", "--contractions", "no_such_muscle=1", "-o", Path("x.obj")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no_such_muscle"), std::string::npos) << r.output;
  // The message lists the rig's muscles itself (it used to point at a `--list` the other
  // command sharing the parser, render, does not have).
  EXPECT_NE(r.output.find("its muscles: frontalis_medial_L, "), std::string::npos) << r.output;
  r = Myoface({"deform", "--rig", kTestRig, "--contractions", "jaw=wide", "-o", Path("x.obj")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("wide"), std::string::npos) << r.output;
  r = Myoface({"deform", "--rig", kTestRig, "--contractions", "jaw", "-o", Path("x.obj")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Myoface({"deform", "--rig", kTestRig, "--expression", "grumpy", "-o", Path("x.obj")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("grumpy"), std::string::npos) << r.output;
  r = Myoface({"deform", "--rig", kTestRig});
  EXPECT_EQ(r.exit_code, 2) << "no -o: " << r.output;
  r = Myoface({"deform", "--rig", Path("absent.json"), "-o", Path("x.obj")});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("absent.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Path("x.obj")));
}

// `compile-landmarks` and `bench` exist when the build has dlib (a core-only build has
// neither).
bool HaveLandmarkCommands() { return Myoface({"compile-landmarks", "--help"}).exit_code == 0; }

TEST_F(Cli, CompileLandmarksRefusesAFileThatIsNotADlibModelAndWritesNothing) {
  if (!HaveLandmarkCommands()) GTEST_SKIP() << "built without dlib";
  {
    std::ofstream f(Path("bad.dat"));
    f << "not a shape predictor\n";
  }
  const CliRun r = Myoface({"compile-landmarks", Path("bad.dat"), "-o", Path("out.myl")});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("dlib shape predictor " + Path("bad.dat")), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(Path("out.myl")));
  EXPECT_EQ(
      Myoface({"compile-landmarks", Path("bad.dat"), "-o", Path("out.myl"), "--leaf-bits", "12"})
          .exit_code,
      2);
}

// Debian's model compiled by the command, then `bench --json` runs the whole chain on it:
// the file is the compact format within issue 17's 30 MB, and the bench's report holds a
// tracked run with every stage timed.
TEST_F(Cli, CompileLandmarksThenBenchRunsTheChainOnTheCompactModel) {
  if (!HaveLandmarkCommands()) GTEST_SKIP() << "built without dlib";
#ifdef MYOFACE_TEST_CROSS_BUILD
  GTEST_SKIP() << "reads the 100 MB model and runs dlib's detector: minutes under emulation; "
                  "the native stage runs it";
#endif
  if (!fs::exists(MYOFACE_DLIB_MODEL)) GTEST_SKIP() << "no dlib model at " << MYOFACE_DLIB_MODEL;
  const char* photo = "/usr/lib/python3/dist-packages/skimage/data/astronaut.png";
  if (!fs::exists(photo)) GTEST_SKIP() << "astronaut.png (python3-skimage) absent";
  CliRun r = Myoface({"compile-landmarks", MYOFACE_DLIB_MODEL, "-o", Path("face68.myl")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(Path("face68.myl")));
  EXPECT_LE(fs::file_size(Path("face68.myl")), 30u * 1000 * 1000);
  {
    std::ifstream f(Path("face68.myl"), std::ios::binary);
    char magic[4] = {};
    f.read(magic, 4);
    EXPECT_EQ(std::string(magic, 4), "MYLM");
  }
  r = Myoface({"bench", "--json", "--frames", "20", "--threads", "1", "--photo", photo,
               "--landmark-model", Path("face68.myl")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output.substr(r.output.find('[')));
  ASSERT_EQ(j.size(), 1u) << r.output;
  EXPECT_EQ(j[0]["landmark_model"], Path("face68.myl"));
  EXPECT_EQ(j[0]["frames"], 20);
  EXPECT_GE(j[0]["tracked"].get<int>(), 15);
  EXPECT_GT(j[0]["fps"].get<double>(), 0.0);
  EXPECT_GT(j[0]["model_load_s"].get<double>(), 0.0);
  EXPECT_GT(j[0]["peak_rss_mb"].get<double>(), 0.0);
  for (const char* stage : {"read", "landmarks", "solve", "deform", "sinks", "total"}) {
    ASSERT_TRUE(j[0]["stages_ms"].contains(stage)) << stage;
    EXPECT_GE(j[0]["stages_ms"][stage]["p99"].get<double>(),
              j[0]["stages_ms"][stage]["median"].get<double>());
  }
  EXPECT_GT(j[0]["stages_ms"]["landmarks"]["median"].get<double>(), 0.0);
}

}  // namespace
}  // namespace myoface::rigc
