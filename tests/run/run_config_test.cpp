// TOML config and option validation of `myoface run`: every bad field gives a message
// naming it (robustness table: "config errors").
#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "run_options.h"

using myoface::run::LoadRunConfig;
using myoface::run::ParseHostPort;
using myoface::run::RunOptions;
using myoface::run::ValidateRunOptions;

namespace {

std::string WriteTemp(const std::string& text) {
  // CTest runs each test in its own process, several at once: the name must differ
  // between processes (it was run_config_0.toml in all of them, so parallel tests
  // overwrote each other's files), not only between calls.
  static int n = 0;
  const std::string path = ::testing::TempDir() + "/run_config_" + std::to_string(getpid()) + "_" +
                           std::to_string(n++) + ".toml";
  std::ofstream(path) << text;
  return path;
}

std::string LoadError(const std::string& text) {
  RunOptions o;
  auto st = LoadRunConfig(WriteTemp(text), &o);
  EXPECT_FALSE(st.ok()) << text;
  return st.message();
}

}  // namespace

TEST(RunConfig, ReadsEverySection) {
  RunOptions o;
  auto st = LoadRunConfig(WriteTemp(R"(
[input]
file = "clip.y4m"
max_width = 800
[rig]
file = "face.myo"
[calibration]
neutral_frames = 12
[record]
csv = "out.csv"
fap = "out.fap"
[preview]
dir = "prev"
every = 5
[solver]
smoothing = false
min_cutoff = 2.5
beta = 0.5
method = "eq4"
[detector]
redetect_every = 7
[run]
threads = 2
detect_ahead = false
max_frames = 100
on_source_loss = "stop"
[[udp]]
host = "127.0.0.1"
port = 9000
protocol = "vmc"
[[udp]]
host = "::1"
port = 11573
protocol = "openseeface"
)"),
                          &o);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(o.input, "clip.y4m");
  EXPECT_EQ(o.max_width, 800);
  EXPECT_EQ(o.rig, "face.myo");
  EXPECT_EQ(o.calibrate_neutral, 12);
  EXPECT_EQ(o.record_csv, "out.csv");
  EXPECT_EQ(o.fap, "out.fap");
  EXPECT_EQ(o.preview_dir, "prev");
  EXPECT_EQ(o.preview_every, 5);
  EXPECT_FALSE(o.smoothing);
  EXPECT_DOUBLE_EQ(o.min_cutoff, 2.5);
  EXPECT_DOUBLE_EQ(o.beta, 0.5);
  EXPECT_EQ(o.method, myoface::SolverMethod::kPaperEq4);
  EXPECT_EQ(o.redetect_every, 7);
  EXPECT_EQ(o.threads, 2);
  EXPECT_FALSE(o.detect_ahead);
  EXPECT_EQ(o.max_frames, 100);
  EXPECT_EQ(o.on_source_loss, myoface::run::SourceLossPolicy::kStop);
  ASSERT_EQ(o.udp.size(), 2u);
  EXPECT_EQ(o.udp[0].host, "127.0.0.1");
  EXPECT_EQ(o.udp[0].port, 9000);
  EXPECT_EQ(o.udp[0].protocol, myoface::sinks::Protocol::kVmc);
  EXPECT_EQ(o.udp[1].host, "::1");
  EXPECT_EQ(o.udp[1].protocol, myoface::sinks::Protocol::kOpenSeeFace);
  EXPECT_TRUE(ValidateRunOptions(o).ok());
}

TEST(RunConfig, KeysAbsentFromTheFileKeepTheirValues) {
  RunOptions o;
  o.preview_every = 42;
  ASSERT_TRUE(LoadRunConfig(WriteTemp("[run]\nthreads = 2\n"), &o).ok());
  EXPECT_EQ(o.preview_every, 42);
  EXPECT_EQ(o.threads, 2);
}

TEST(RunConfig, ErrorsNameTheField) {
  EXPECT_NE(LoadError("[run]\nthreads = 9\n").find("run.threads"), std::string::npos);
  EXPECT_NE(LoadError("[run]\nthreads = \"two\"\n").find("run.threads"), std::string::npos);
  EXPECT_NE(LoadError("[solver]\nbeta = -1.0\n").find("solver.beta"), std::string::npos);
  EXPECT_NE(LoadError("[solver]\nbetta = 1.0\n").find("solver.betta"), std::string::npos);
  EXPECT_NE(LoadError("[nosuch]\nx = 1\n").find("nosuch"), std::string::npos);
  EXPECT_NE(LoadError("[preview]\nevery = 0\n").find("preview.every"), std::string::npos);
  EXPECT_NE(LoadError("[run]\non_source_loss = \"maybe\"\n").find("run.on_source_loss"),
            std::string::npos);
  EXPECT_NE(LoadError("[[udp]]\nhost = \"h\"\nport = 70000\n").find("udp[0].port"),
            std::string::npos);
  EXPECT_NE(LoadError("[[udp]]\nhost = \"h\"\n").find("udp[0]"), std::string::npos);
  EXPECT_NE(LoadError("[[udp]]\nhost = \"h\"\nport = 1\ncolour = 2\n").find("udp[0].colour"),
            std::string::npos);
}

TEST(RunConfig, SyntaxErrorGivesLineAndColumn) {
  std::string msg = LoadError("[run]\nthreads = = 2\n");
  EXPECT_NE(msg.find(":2:"), std::string::npos) << msg;
}

TEST(RunConfig, MissingFileIsAnError) {
  RunOptions o;
  auto st = LoadRunConfig("/nonexistent/dir/myoface.toml", &o);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("/nonexistent/dir/myoface.toml"), std::string::npos);
}

TEST(RunOptions, ValidationCatchesConflictsAndBadValues) {
  RunOptions o;
  o.input = "a.png";
  o.landmarks = "a.csv";
  EXPECT_FALSE(ValidateRunOptions(o).ok());
  // An unknown protocol never reaches the options: the file's reader names it.
  RunOptions p;
  auto st = LoadRunConfig(
      WriteTemp("[[udp]]\nhost = \"127.0.0.1\"\nport = 9000\nprotocol = \"osc\"\n"), &p);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("osc"), std::string::npos) << st.message();
}

TEST(RunConfig, VmcNameSetAndRootPosition) {
  RunOptions o;
  EXPECT_EQ(o.vmc_names, myoface::sinks::VmcNames::kVrm0);
  EXPECT_FALSE(o.vmc_root_position);
  ASSERT_TRUE(
      LoadRunConfig(WriteTemp("[stream]\nvmc_names = \"arkit\"\nvmc_root_position = true\n"), &o)
          .ok());
  EXPECT_EQ(o.vmc_names, myoface::sinks::VmcNames::kArkit);
  EXPECT_TRUE(o.vmc_root_position);
  EXPECT_TRUE(ValidateRunOptions(o).ok());
  auto st = LoadRunConfig(WriteTemp("[stream]\nvmc_names = \"vrm2\"\n"), &o);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("stream.vmc_names"), std::string::npos) << st.message();
}

TEST(ParseHostPort, AcceptsNamesIPv4AndBracketedIPv6) {
  std::string h;
  int p = 0;
  ASSERT_TRUE(ParseHostPort("localhost:9000", &h, &p).ok());
  EXPECT_EQ(h, "localhost");
  EXPECT_EQ(p, 9000);
  ASSERT_TRUE(ParseHostPort("[::1]:39539", &h, &p).ok());
  EXPECT_EQ(h, "::1");
  EXPECT_EQ(p, 39539);
  EXPECT_FALSE(ParseHostPort("localhost", &h, &p).ok());
  EXPECT_FALSE(ParseHostPort("localhost:0", &h, &p).ok());
  EXPECT_FALSE(ParseHostPort("localhost:99999", &h, &p).ok());
  EXPECT_FALSE(ParseHostPort("localhost:12ab", &h, &p).ok());
  EXPECT_FALSE(ParseHostPort("[::1]9000", &h, &p).ok());
}
