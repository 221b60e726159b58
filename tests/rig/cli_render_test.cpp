// The rig subcommands of the real `myoface` executable (MYOFACE_CLI): render,
// inspect, export-gltf and generate-rig, on the built-in default rig and via --rig.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string output;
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

std::string Head(const fs::path& p, size_t n) {
  std::ifstream in(p, std::ios::binary);
  std::string s(n, '\0');
  in.read(&s[0], static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(in.gcount()));
  return s;
}

class RigCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("myoface_rigcli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RigCli, RenderExpressionWritesPng) {
  const fs::path out = dir_ / "happy.png";
  const CliRun r = Myoface({"render", "--expression", "happiness", "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("built-in default rig"), std::string::npos) << r.output;
  EXPECT_EQ(Head(out, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST_F(RigCli, RenderContractionsViewsAndOverlays) {
  const fs::path out = dir_ / "pose.png";
  const CliRun r = Myoface({"render", "--contractions", "zygomatic_major_L=6,jaw=0.4", "--yaw",
                            "25", "--pitch", "-10", "--wireframe", "--muscles", "--landmarks",
                            "--size", "128", "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("128x128"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(RigCli, RenderRejectsUnknownNames) {
  const CliRun a = Myoface({"render", "--expression", "smirk", "-o", (dir_ / "a.png").string()});
  EXPECT_EQ(a.exit_code, 2) << a.output;
  EXPECT_NE(a.output.find("smirk"), std::string::npos) << a.output;
  const CliRun b = Myoface({"render", "--contractions", "nope=1", "-o", (dir_ / "b.png").string()});
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_NE(b.output.find("nope"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("its muscles: frontalis_medial_L, "), std::string::npos) << b.output;
  const CliRun c =
      Myoface({"render", "--contractions", "jaw=0.2,,jaw=0.3", "-o", (dir_ / "c.png").string()});
  EXPECT_EQ(c.exit_code, 2) << "an empty item is an error for render as for deform: " << c.output;
  EXPECT_FALSE(fs::exists(dir_ / "a.png"));
  EXPECT_FALSE(fs::exists(dir_ / "c.png"));
}

TEST_F(RigCli, InspectReportsFullRankOfTheDefaultRig) {
  const CliRun r = Myoface({"inspect"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rank 29 of 29 (full column rank)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("condition number"), std::string::npos);
  EXPECT_NE(r.output.find("blink_L"), std::string::npos);
}

TEST_F(RigCli, ExportGltfAndGenerateRigWithRig) {
  const fs::path glb = dir_ / "face.glb";
  const CliRun r = Myoface({"export-gltf", "-o", glb.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Head(glb, 4), "glTF");
  const CliRun g = Myoface({"generate-rig", "-o", (dir_ / "gen").string()});
  ASSERT_EQ(g.exit_code, 0) << g.output;
  // --rig: the generated JSON renders and inspects like the built-in copy.
  const CliRun i = Myoface({"inspect", "--rig", (dir_ / "gen" / "rig.json").string()});
  ASSERT_EQ(i.exit_code, 0) << i.output;
  EXPECT_NE(i.output.find("full column rank"), std::string::npos) << i.output;
}

TEST_F(RigCli, RendersTheWatersImport) {
  const fs::path waters = MYOFACE_WATERS_DIR;
  if (!fs::exists(waters / "faceline.dat")) GTEST_SKIP() << "Parke-Waters data not at " << waters;
  const fs::path json = dir_ / "waters.json";
  const CliRun imp = Myoface({"import-waters", waters.string(), "-o", json.string()});
  ASSERT_EQ(imp.exit_code, 0) << imp.output;
  const CliRun r = Myoface({"render", "--rig", json.string(), "--contact-sheet", "--size", "96",
                            "--muscles", "-o", (dir_ / "w.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "w.png"));
}

}  // namespace
