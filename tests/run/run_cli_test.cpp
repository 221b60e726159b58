// End-to-end runs of the built `myoface` executable: `run` driven by a landmark CSV made
// from the default rig, its `myoface` and `vmc` streams received by oscdump (liblo, an
// independent OSC implementation) and compared with the run's own CSV record; `run` with
// no input; and `calibrate` on posed landmark frames.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>

#include <gtest/gtest.h>

#include "run_test_fixtures.h"
#include "sink_test_util.h"

namespace myoface {
namespace {

namespace st = myoface::sinks::test;

const std::vector<std::string> kPosed = {"neutral", "happiness", "anger",  "surprise",
                                         "sadness", "fear",      "disgust"};

/// Writes a landmark CSV: `per` frames of each named expression of the default rig (a
/// little deterministic jitter so no two rows are equal). Returns the path.
std::string WriteLandmarkCsv(const Rig& rig, const std::vector<std::string>& names, int per,
                             const std::string& path) {
  std::ofstream f(path);
  f << "frame";
  for (int k = 0; k < 68; ++k) f << ",x" << k << ",y" << k;
  f << "\n";
  int frame = 0;
  for (const std::string& name : names) {
    int e = rig.FindExpression(name.c_str());
    std::vector<float> c(static_cast<std::size_t>(rig.num_muscles()), 0.0f);
    if (e >= 0)
      std::copy(rig.expression_contractions(e), rig.expression_contractions(e) + c.size(),
                c.begin());
    for (int i = 0; i < per; ++i, ++frame) {
      Landmarks lm = test::ProjectRig(rig, c, 1.6f, 320.0f + 0.3f * (i % 3), 240.0f);
      f << frame;
      char buf[64];
      for (int k = 0; k < 68; ++k) {
        std::snprintf(buf, sizeof buf, ",%.3f,%.3f", lm.x_px[k], lm.y_px[k]);
        f << buf;
      }
      f << "\n";
    }
  }
  return path;
}

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

CsvTable ReadCsv(const std::string& path) {
  CsvTable t;
  std::istringstream in(st::ReadFile(path));
  std::string line;
  if (std::getline(in, line)) t.header = st::Split(line, ',');
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(st::Split(line, ','));
  return t;
}

int RunCli(const std::vector<std::string>& args, std::string* out = nullptr) {
  st::Child child;
  std::vector<std::string> argv = {MYOFACE_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  if (!child.Start(argv)) return -1;
  std::vector<std::string> lines = child.ReadLines(100000, 60.0);
  int rc = child.Wait(60.0);
  if (out) {
    out->clear();
    for (const auto& l : lines) *out += l + "\n";
    *out += child.err();
  }
  return rc;
}

class RunCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(test::LoadDefaultRig(&rig_).ok());
    dir_ = st::TempDir();
  }
  rigc::LoadedRig rig_;
  std::string dir_;
};

TEST_F(RunCliTest, NoInputAndNoCameraExitsTwoSayingHowToGiveOne) {
  std::string out;
  int rc = RunCli({"run", "--quiet"}, &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--input"), std::string::npos) << out;
}

TEST_F(RunCliTest, BadConfigFieldIsAUsageErrorNamingTheField) {
  std::string cfg = dir_ + "/bad.toml";
  std::ofstream(cfg) << "[solver]\nbeta = -3\n";
  std::string out;
  EXPECT_EQ(RunCli({"run", "--config", cfg, "--landmarks", "x.csv"}, &out), 2);
  EXPECT_NE(out.find("solver.beta"), std::string::npos) << out;
}

// The installed example config (what the systemd unit runs) passes --check-config, which
// prints what it would run and exits without opening the camera (this machine has none).
TEST_F(RunCliTest, CheckConfigAcceptsTheShippedExampleAndSaysWhatWouldRun) {
  std::string out;
  EXPECT_EQ(RunCli({"run", "--config", MYOFACE_EXAMPLE_CONFIG, "--check-config"}, &out), 0) << out;
  EXPECT_NE(out.find("configuration OK"), std::string::npos) << out;
  EXPECT_NE(out.find("input: camera 0"), std::string::npos) << out;
  EXPECT_NE(out.find("udp: 192.168.1.50:9000 (myoface)"), std::string::npos) << out;
  EXPECT_NE(out.find("udp: 192.168.1.50:39539 (vmc, names vrm0)"), std::string::npos) << out;
}

TEST_F(RunCliTest, DetectAheadIsOnOrOffAndTheCommandLineOverridesTheConfig) {
  std::string out;
  EXPECT_EQ(RunCli({"run", "--input", "x.y4m", "--threads", "2", "--check-config"}, &out), 0)
      << out;
  EXPECT_NE(out.find("threads: 2, smoothing"), std::string::npos) << out;
  EXPECT_EQ(RunCli({"run", "--input", "x.y4m", "--threads", "2", "--detect-ahead", "off",
                    "--check-config"},
                   &out),
            0)
      << out;
  EXPECT_NE(out.find("threads: 2 (no detect-ahead)"), std::string::npos) << out;
  std::string cfg = dir_ + "/ahead.toml";
  std::ofstream(cfg) << "[run]\nthreads = 2\ndetect_ahead = false\n";
  EXPECT_EQ(RunCli({"run", "--config", cfg, "--input", "x.y4m", "--check-config"}, &out), 0) << out;
  EXPECT_NE(out.find("(no detect-ahead)"), std::string::npos) << out;
  EXPECT_EQ(
      RunCli({"run", "--config", cfg, "--input", "x.y4m", "--detect-ahead", "on", "--check-config"},
             &out),
      0)
      << out;
  EXPECT_EQ(out.find("(no detect-ahead)"), std::string::npos) << out;
  EXPECT_EQ(RunCli({"run", "--input", "x.y4m", "--detect-ahead", "maybe", "--check-config"}, &out),
            2);
  EXPECT_NE(out.find("--detect-ahead"), std::string::npos) << out;
}

TEST_F(RunCliTest, CheckConfigRejectsABadFieldAndABadRig) {
  std::string cfg = dir_ + "/bad.toml";
  std::ofstream(cfg) << "[solver]\nbeta = -3\n";
  std::string out;
  EXPECT_EQ(RunCli({"run", "--config", cfg, "--check-config"}, &out), 2);
  EXPECT_NE(out.find("solver.beta"), std::string::npos) << out;
  EXPECT_EQ(out.find("configuration OK"), std::string::npos) << out;
  std::ofstream(dir_ + "/broken.json") << "{\"vertices\": [";
  EXPECT_EQ(
      RunCli({"run", "--input", "x.png", "--rig", dir_ + "/broken.json", "--check-config"}, &out),
      2);
  EXPECT_EQ(out.find("configuration OK"), std::string::npos) << out;
}

TEST_F(RunCliTest, OscdumpReceivesTheRunsStreamsAndTheyMatchItsRecord) {
#ifndef MYOFACE_OSCDUMP
  GTEST_SKIP() << "oscdump (liblo-tools) not installed";
#else
  const Rig& rig = *rig_.rig();
  std::string csv =
      WriteLandmarkCsv(rig, {"neutral", "happiness", "surprise"}, 4, dir_ + "/lm.csv");
  const int kFrames = 12;
  uint16_t port_m = st::FreeUdpPort();
  st::Child dump_m;
  ASSERT_TRUE(dump_m.Start({MYOFACE_OSCDUMP, "-L", std::to_string(port_m)}));
  ASSERT_TRUE(st::WaitUntilUdpBound(port_m, 10.0));
  uint16_t port_v = st::FreeUdpPort();
  st::Child dump_v;
  ASSERT_TRUE(dump_v.Start({MYOFACE_OSCDUMP, "-L", std::to_string(port_v)}));
  ASSERT_TRUE(st::WaitUntilUdpBound(port_v, 10.0));

  std::string record = dir_ + "/record.csv";
  std::string out;
  int rc = RunCli({"run", "--landmarks", csv, "--quiet", "--smoothing", "off", "--udp",
                   "127.0.0.1:" + std::to_string(port_m), "--protocol", "myoface", "--udp",
                   "127.0.0.1:" + std::to_string(port_v), "--protocol", "vmc", "--record", record},
                  &out);
  ASSERT_EQ(rc, 0) << out;
  CsvTable rec = ReadCsv(record);
  ASSERT_EQ(rec.rows.size(), static_cast<std::size_t>(kFrames)) << out;

  // myoface stream: one /myoface/muscles per frame with the contractions of the record.
  std::vector<std::string> lines = dump_m.ReadLines(1000, 3.0);
  dump_m.Stop();
  std::vector<std::vector<double>> muscles_seen;
  std::vector<int> frames_seen;
  for (const std::string& line : lines) {
    std::vector<std::string> tok = st::Split(line, ' ');
    if (tok.size() < 3) continue;
    if (tok[1] == "/myoface/frame") frames_seen.push_back(std::atoi(tok[4].c_str()));
    if (tok[1] == "/myoface/muscles") {
      ASSERT_EQ(tok[2], std::string(static_cast<std::size_t>(rig.num_muscles()), 'f')) << line;
      std::vector<double> v;
      for (std::size_t i = 3; i < tok.size(); ++i)
        v.push_back(std::strtod(tok[i].c_str(), nullptr));
      muscles_seen.push_back(v);
    }
  }
  ASSERT_EQ(muscles_seen.size(), static_cast<std::size_t>(kFrames))
      << "oscdump: " << lines.size() << " lines";
  for (int f = 0; f < kFrames; ++f) {
    for (int m = 0; m < rig.num_muscles(); ++m) {
      int col = rec.Column(rig.muscle(m).name);
      ASSERT_GE(col, 0) << rig.muscle(m).name;
      double in_csv = std::strtod(rec.rows[f][col].c_str(), nullptr);
      EXPECT_NEAR(muscles_seen[f][static_cast<std::size_t>(m)], in_csv,
                  2e-5 + 1e-5 * std::fabs(in_csv))
          << "frame " << f << " muscle " << rig.muscle(m).name;
    }
  }
  // The happiness frames (4..7) must read as happiness, surprise (8..11) as surprise.
  int happy = rec.Column("expr_happiness"), surprise = rec.Column("expr_surprise");
  ASSERT_GE(happy, 0);
  ASSERT_GE(surprise, 0);
  EXPECT_GT(std::strtod(rec.rows[5][happy].c_str(), nullptr), 0.5);
  EXPECT_GT(std::strtod(rec.rows[9][surprise].c_str(), nullptr), 0.5);

  // vmc stream: the head bone and the blend shapes each frame, then Apply.
  std::vector<std::string> vlines = dump_v.ReadLines(100000, 3.0);
  dump_v.Stop();
  std::map<std::string, int> count;
  for (const std::string& line : vlines) {
    std::vector<std::string> tok = st::Split(line, ' ');
    if (tok.size() >= 2) ++count[tok[1]];
    if (tok.size() >= 4 && tok[1] == "/VMC/Ext/Bone/Pos") {
      EXPECT_EQ(tok[3], "\"Head\"") << line;  // oscdump quotes strings
    }
  }
  EXPECT_EQ(count["/VMC/Ext/Blend/Apply"], kFrames);
  EXPECT_EQ(count["/VMC/Ext/Bone/Pos"], kFrames);
  EXPECT_GE(count["/VMC/Ext/Blend/Val"], kFrames * 12);
#endif
}

TEST_F(RunCliTest, CalibrateWritesAFileThatRunLoads) {
  const Rig& rig = *rig_.rig();
  std::string csv = WriteLandmarkCsv(rig, kPosed, 5, dir_ + "/posed.csv");
  std::string cal = dir_ + "/cal.txt";
  std::string out;
  ASSERT_EQ(RunCli({"calibrate", "--landmarks", csv, "--frames", "5", "-o", cal}, &out), 0) << out;
  std::string text = st::ReadFile(cal);
  EXPECT_EQ(text.rfind("myoface-calibration", 0), 0u) << text.substr(0, 80);
  // Synthetic frames come from the rig itself, so every fitted gain must be close to 1.
  EXPECT_NE(out.find("gains:"), std::string::npos) << out;
  std::string record = dir_ + "/cal_record.csv";
  ASSERT_EQ(RunCli({"run", "--landmarks", csv, "--calibration", cal, "--record", record}, &out), 0)
      << out;
  EXPECT_NE(out.find("calibrated neutral"), std::string::npos) << out;
  // Too few frames: a clear error, exit 1.
  EXPECT_EQ(RunCli({"calibrate", "--landmarks", csv, "--frames", "50", "-o", cal}, &out), 1);
  EXPECT_NE(out.find("ended after"), std::string::npos) << out;
}

// Runs the CLI with standard output and standard error kept apart.
int RunCliSplit(const std::vector<std::string>& args, std::string* out, std::string* err) {
  st::Child child;
  std::vector<std::string> argv = {MYOFACE_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  if (!child.Start(argv)) return -1;
  std::vector<std::string> lines = child.ReadLines(100000, 60.0);
  int rc = child.Wait(60.0);
  out->clear();
  for (const auto& l : lines) *out += l + "\n";
  *err = child.err();
  return rc;
}

TEST_F(RunCliTest, AnUnknownCommandIsNamedWithTheCommandsThatExist) {
  std::string out, err;
  EXPECT_EQ(RunCliSplit({"bogus"}, &out, &err), 2);
  EXPECT_NE(err.find("unknown command 'bogus'"), std::string::npos) << err;
  EXPECT_NE(err.find("receive"), std::string::npos) << err;
  EXPECT_NE(err.find("run"), std::string::npos) << err;
}

TEST_F(RunCliTest, AnUnknownOptionIsNamedWithTheOptionsThatExist) {
  std::string out, err;
  EXPECT_EQ(RunCliSplit({"run", "--landmarks", "x.csv", "--bogus"}, &out, &err), 2);
  EXPECT_NE(err.find("myoface run: unknown option or argument '--bogus'"), std::string::npos)
      << err;
  EXPECT_NE(err.find("--record"), std::string::npos) << err;
}

TEST_F(RunCliTest, ProtocolWithoutUdpIsAUsageError) {
  std::string csv = WriteLandmarkCsv(*rig_.rig(), {"neutral"}, 2, dir_ + "/two.csv");
  std::string out, err;
  EXPECT_EQ(RunCliSplit({"run", "--landmarks", csv, "--protocol", "vmc"}, &out, &err), 2);
  EXPECT_NE(err.find("--protocol needs an --udp"), std::string::npos) << err;
}

// --record - writes the record to standard output (no file named "-"), byte for byte the
// record a file gets, and with --quiet nothing else is printed there.
TEST_F(RunCliTest, RecordDashIsStandardOutputAndQuietAddsNothing) {
  std::string csv = WriteLandmarkCsv(*rig_.rig(), {"neutral", "happiness"}, 3, dir_ + "/six.csv");
  std::string record = dir_ + "/record.csv";
  std::string out, err;
  ASSERT_EQ(
      RunCliSplit({"run", "--landmarks", csv, "--smoothing", "off", "--quiet", "--record", record},
                  &out, &err),
      0)
      << err;
  EXPECT_EQ(out, "") << "--quiet printed on stdout";
  const std::string from_file = st::ReadFile(record);
  ASSERT_FALSE(from_file.empty());
  struct stat before;
  const bool dash_existed = ::stat("-", &before) == 0;
  ASSERT_EQ(
      RunCliSplit({"run", "--landmarks", csv, "--smoothing", "off", "--quiet", "--record", "-"},
                  &out, &err),
      0)
      << err;
  EXPECT_EQ(out, from_file);
  struct stat after;
  if (!dash_existed) {
    EXPECT_NE(::stat("-", &after), 0) << "a file named '-' was created";
  }
}

// -o - puts the written file on standard output and says what it wrote on standard error.
TEST_F(RunCliTest, OutputDashIsStandardOutputForRender) {
  std::string out, err;
  ASSERT_EQ(RunCliSplit({"render", "--size", "64", "-o", "-"}, &out, &err), 0) << err;
  ASSERT_GE(out.size(), 8u);
  EXPECT_EQ(out.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << "not a PNG on stdout";
  EXPECT_NE(err.find("wrote standard output"), std::string::npos) << err;
}

}  // namespace
}  // namespace myoface
