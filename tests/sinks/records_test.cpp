// CSV record, landmark CSV and FAP writers: formats checked by parsing the files here
// (the landmark CSV also by the platform's own reader), write failures (/dev/full,
// unwritable paths) reported and counted, no per-frame allocation.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/platform/input/landmark_csv.h"
#include "myoface/platform/sinks/csv_record_writer.h"
#include "myoface/platform/sinks/fap_writer.h"
#include "myoface/platform/sinks/landmark_csv_writer.h"
#include "sink_test_util.h"

namespace myoface::sinks {
namespace {

using test::MakeLandmarks;
using test::MakeState;
using test::Split;
using test::TestRig;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines = Split(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

struct Captured {
  std::vector<std::string> lines;
  static void Log(void* ctx, const char* line) {
    static_cast<Captured*>(ctx)->lines.push_back(line);
  }
};

class RecordsTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::TempDir(); }
  void TearDown() override {
    for (const std::string& f : files_) std::remove(f.c_str());
    ::rmdir(dir_.c_str());
  }
  std::string File(const char* name) {
    files_.push_back(dir_ + "/" + name);
    return files_.back();
  }
  std::string dir_;
  std::vector<std::string> files_;
};

TEST_F(RecordsTest, CsvRecordHeaderAndRows) {
  TestRig rig;
  const std::string path = File("record.csv");
  CsvRecordWriter w;
  ASSERT_TRUE(w.Open(path.c_str(), rig.names()).ok());
  std::vector<FaceState> states;
  float arkit[52];
  for (int i = 0; i < 52; ++i) arkit[i] = 0.01f * static_cast<float>(i);
  for (int n = 0; n < 3; ++n) {
    states.push_back(MakeState(rig, n));
    ASSERT_TRUE(w.Write(states.back(), n == 1 ? arkit : nullptr).ok());
  }
  states[2].pose.roll_deg = NAN;  // written after: only for the expectation below
  FaceState bad = MakeState(rig, 3);
  bad.pose.roll_deg = NAN;
  ASSERT_TRUE(w.Write(bad).ok());
  ASSERT_TRUE(w.Close().ok());
  EXPECT_EQ(w.rows(), 4u);

  std::vector<std::string> lines = Lines(test::ReadFile(path));
  ASSERT_EQ(lines.size(), 5u);
  const std::string fixed =
      "frame,time,success,yaw,pitch,roll,tx,ty,scale,zygomatic_major_L,zygomatic_major_R,frontalis_"
      "inner_L,"
      "orbicularis_oris,jaw_rotation,expr_neutral,expr_happiness,expr_anger,expr_surprise,expr_"
      "sadness,"
      "expr_fear,expr_disgust,expr_blink,expr_jaw_open,AU01,AU02,AU04,AU12,AU15,AU18,AU20,AU26,";
  EXPECT_EQ(lines[0].substr(0, fixed.size()), fixed);
  const std::vector<std::string> h = Split(lines[0], ',');
  const size_t columns = h.size();
  // The ARKit shapes the retargeting maps: 52 less the 13 without any source.
  ASSERT_EQ(columns, 9u + 5 + 9 + 8 + 39 + 6);
  EXPECT_EQ(h[31], "arkit_eyeBlinkLeft");
  EXPECT_EQ(h[columns - 7], "arkit_noseSneerRight");
  EXPECT_EQ(h[columns - 6], "eye_open_L");
  EXPECT_EQ(h[columns - 1], "gaze_pitch_R");
  int jaw_open = -1;
  for (size_t i = 31; i < columns - 6; ++i) {
    EXPECT_NE(h[i], "arkit_tongueOut") << "not estimated: no column";
    EXPECT_NE(h[i], "arkit_mouthClose") << "not estimated: no column";
    if (h[i] == "arkit_jawOpen") jaw_open = static_cast<int>(i);
  }
  ASSERT_GT(jaw_open, 0);
  EXPECT_NEAR(std::stod(Split(lines[2], ',')[static_cast<size_t>(jaw_open)]), 0.17, 1e-6)
      << "ARKit index 17";
  EXPECT_EQ(Split(lines[1], ',')[static_cast<size_t>(jaw_open)], "")
      << "no values given: empty cells";
  for (int n = 0; n < 3; ++n) {
    std::vector<std::string> c = Split(lines[1 + n], ',');
    ASSERT_EQ(c.size(), columns) << lines[1 + n];
    const FaceState s = MakeState(rig, n);
    EXPECT_EQ(std::stoi(c[0]), n);
    EXPECT_NEAR(std::stod(c[1]), s.time_s, 1e-6);
    EXPECT_EQ(c[2], s.valid ? "1" : "0");
    const double expect[6] = {s.pose.yaw_deg, s.pose.pitch_deg, s.pose.roll_deg,
                              s.pose.tx_px,   s.pose.ty_px,     s.pose.scale};
    for (int i = 0; i < 6; ++i)
      EXPECT_NEAR(std::stod(c[3 + i]), expect[i], 1e-5 * (1 + std::fabs(expect[i])));
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(std::stod(c[9 + i]), s.contraction[i], 1e-6);
    EXPECT_NEAR(std::stod(c[14 + 1]), 0.625, 1e-7);  // expr_happiness
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(std::stod(c[23 + i]), s.au_intensity[i], 1e-6);
    // Eyes: openness, then the gaze cells empty while gaze_valid is false.
    EXPECT_NEAR(std::stod(c[columns - 6]), s.eye_left.openness, 1e-6);
    EXPECT_EQ(c[columns - 5], "");
    EXPECT_EQ(c[columns - 4], "");
  }
  std::vector<std::string> last = Split(lines[4], ',');
  EXPECT_EQ(last[5], "") << "a non-finite value is an empty cell";
}

TEST_F(RecordsTest, CsvRecordRejectsAFrameOfAnotherRig) {
  TestRig rig;
  CsvRecordWriter w;
  ASSERT_TRUE(w.Open(File("other.csv").c_str(), rig.names()).ok());
  FaceState s = MakeState(rig, 0);
  s.num_muscles = 3;
  EXPECT_EQ(w.Write(s).code(), StatusCode::kInvalidArgument);
}

TEST_F(RecordsTest, UnwritablePathsGiveAClearError) {
  TestRig rig;
  CsvRecordWriter w;
  Status st = w.Open("/nonexistent-dir/out.csv", rig.names());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(std::string(st.message()).find("/nonexistent-dir/out.csv"), std::string::npos)
      << st.message();
  EXPECT_FALSE(w.Write(MakeState(rig, 0)).ok())
      << "writing to a writer that never opened fails, no crash";
  LandmarkCsvWriter lw;
  EXPECT_FALSE(lw.Open(dir_.c_str()).ok()) << "a directory is not a file";
  lw.Write(MakeLandmarks(0));  // harmless
  FapWriter fw;
  FapConfig cfg;
  cfg.fdp.p3_5[0] = 30;
  cfg.fdp.p3_6[0] = -30;
  cfg.fdp.p3_5[1] = cfg.fdp.p3_6[1] = 40;
  cfg.fdp.p2_2[1] = -20;
  cfg.fdp.p8_3[0] = 25;
  cfg.fdp.p8_4[0] = -25;
  cfg.fdp.p3_1[1] = 45;
  cfg.fdp.p3_3[1] = 35;
  st = fw.Open("/proc/version/x.fap", cfg);
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(std::string(st.message()).find("x.fap"), std::string::npos);
}

TEST_F(RecordsTest, DiskFullIsReportedOnceAndStopsThatFile) {
  if (::access("/dev/full", W_OK) != 0) GTEST_SKIP() << "/dev/full not available";
  TestRig rig;
  Captured log;
  CsvRecordWriter w;
  ASSERT_TRUE(w.Open("/dev/full", rig.names(), Captured::Log, &log).ok());
  FaceState s = MakeState(rig, 0);
  for (int n = 0; n < 1000; ++n) {  // ~125 KB: the first 32 KiB flush fails
    s.frame = static_cast<uint64_t>(n);
    ASSERT_TRUE(w.Write(s).ok()) << "a write failure must not fail the frame";
  }
  EXPECT_FALSE(w.Flush().ok()) << "the file stopped: its flush says so";
  // One failed write, then the file is stopped: later rows are only counted as dropped
  // (appending after a freed disk spliced half rows into the file).
  EXPECT_EQ(w.stats().write_errors, 1u);
  EXPECT_GT(w.stats().bytes_dropped, 100000u);
  ASSERT_EQ(log.lines.size(), 1u) << "reported once";
  EXPECT_NE(log.lines[0].find("No space left"), std::string::npos) << log.lines[0];
  Status st = w.Close();
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(std::string(st.message()).find("/dev/full"), std::string::npos) << st.message();
}

FapConfig TestFap();

// A regular file on a disk that fills (RLIMIT_FSIZE in a child process: writes past the
// limit fail with EFBIG, as ENOSPC would): the CSV keeps only whole rows, 0..N-1 in order,
// and the FAP file's header count is the number of whole frames it holds.
TEST_F(RecordsTest, AFillingDiskLeavesOnlyWholeRowsAndAHeaderThatMatches) {
  const std::string csv_path = File("filling.csv"), fap_path = File("filling.fap");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit r{20000, 20000};
    ::setrlimit(RLIMIT_FSIZE, &r);
    TestRig rig;
    CsvRecordWriter w;
    FapWriter fap;
    if (!w.Open(csv_path.c_str(), rig.names()).ok()) ::_exit(3);
    if (!fap.Open(fap_path.c_str(), TestFap()).ok()) ::_exit(4);
    for (int n = 0; n < 3000; ++n) {
      FaceState s = MakeState(rig, n);
      s.frame = static_cast<uint64_t>(n);
      (void)w.Write(s);
      StreamFrame frame;
      frame.state = &s;
      fap.Write(frame);
    }
    const bool csv_failed = !w.Close().ok(), fap_failed = !fap.Close().ok();
    ::_exit(csv_failed && fap_failed ? 0 : 5);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "both files must report the lost data";
  const std::string csv = test::ReadFile(csv_path);
  ASSERT_FALSE(csv.empty());
  EXPECT_LE(csv.size(), 20000u);
  EXPECT_EQ(csv.back(), '\n') << "the file ends inside a row";
  std::vector<std::string> lines = Lines(csv);
  ASSERT_GE(lines.size(), 2u);
  const std::size_t fields = Split(lines[0], ',').size();
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> f = Split(lines[i], ',');
    ASSERT_EQ(f.size(), fields) << "row " << i;
    EXPECT_EQ(f[0], std::to_string(i - 1)) << "rows in order, none spliced";
  }
  const std::string fap = test::ReadFile(fap_path);
  ASSERT_FALSE(fap.empty());
  EXPECT_EQ(fap.back(), '\n');
  std::vector<std::string> fl = Lines(fap);
  ASSERT_GE(fl.size(), 1u);
  EXPECT_EQ((fl.size() - 1) % 2, 0u) << "half a frame";
  std::istringstream header(fl[0]);
  std::string version, name;
  double rate = 0;
  std::size_t count = 0;
  header >> version >> name >> rate >> count;
  EXPECT_EQ(count, (fl.size() - 1) / 2);
  EXPECT_LT(count, 3000u);
}

TEST_F(RecordsTest, LandmarkCsvFormat) {
  const std::string path = File("landmarks.csv");
  LandmarkCsvWriter w;
  ASSERT_TRUE(w.Open(path.c_str(), 68).ok());
  w.Write(MakeLandmarks(0, /*with_missing=*/true));
  Landmarks lost = MakeLandmarks(1);
  lost.success = false;
  w.Write(lost);
  ASSERT_TRUE(w.Close().ok());
  std::vector<std::string> lines = Lines(test::ReadFile(path));
  ASSERT_EQ(lines.size(), 3u);
  std::vector<std::string> h = Split(lines[0], ',');
  ASSERT_EQ(h.size(), 1u + 136);
  EXPECT_EQ(h[0], "frame");
  EXPECT_EQ(h[1], "x0");
  EXPECT_EQ(h[2], "y0");
  EXPECT_EQ(h[136], "y67");
  std::vector<std::string> r = Split(lines[1], ',');
  ASSERT_EQ(r.size(), 137u);
  EXPECT_EQ(r[0], "0");
  Landmarks lm = MakeLandmarks(0);
  for (int k = 0; k < 68; ++k) {
    if (k == 5) {
      EXPECT_EQ(r[1 + 2 * k], "");
      EXPECT_EQ(r[2 + 2 * k], "");
      continue;
    }
    EXPECT_NEAR(std::stod(r[1 + 2 * k]), lm.x_px[k], 1e-3);
    EXPECT_NEAR(std::stod(r[2 + 2 * k]), lm.y_px[k], 1e-3);
  }
  std::vector<std::string> l = Split(lines[2], ',');
  ASSERT_EQ(l.size(), 137u);
  EXPECT_EQ(l[0], "1");
  for (size_t i = 1; i < l.size(); ++i) EXPECT_EQ(l[i], "") << "no face: every point missing";
}

// What the writer writes (`run --record-landmarks`, `detect --csv`), the reader
// (`--landmarks`) reads back: every row, missing points as missing, and a coordinate the
// reader would refuse (|v| >= 1e6, which would cost it the whole row) written as missing.
TEST_F(RecordsTest, LandmarkCsvRoundTripsThroughTheReaderWithoutAllocating) {
  const std::string path = File("roundtrip.csv");
  {
    LandmarkCsvWriter w;
    ASSERT_TRUE(w.Open(path.c_str(), 68).ok());
    Landmarks lm;
    lm.count = 68;
    lm.success = true;
    for (int f = 0; f < 5; ++f) {
      lm.frame = static_cast<uint64_t>(f * 2);
      for (int i = 0; i < 68; ++i) {
        lm.x_px[i] = 0.25f * static_cast<float>(i) + static_cast<float>(f);
        lm.y_px[i] = 100.0f - static_cast<float>(i);
      }
      lm.x_px[3] = f == 1 ? std::nanf("") : 3.0f;
      lm.y_px[7] = f == 3 ? 2.0e6f : 93.0f;
      myoface::test::AllocCounter counter;
      w.Write(lm);
      EXPECT_EQ(counter.count(), 0u) << "row " << f;
    }
    ASSERT_TRUE(w.Close().ok());
  }
  platform::LandmarkCsvSource src(path);
  ASSERT_TRUE(src.Open().ok());
  ASSERT_EQ(src.point_count(), 68);
  Landmarks lm;
  Status why;
  for (int f = 0; f < 5; ++f) {
    ASSERT_EQ(src.Next(&lm, &why), FrameResult::kFrame) << "row " << f << ": " << why.message();
    EXPECT_EQ(lm.frame, static_cast<uint64_t>(2 * f));
    EXPECT_NEAR(lm.x_px[10], 2.5f + static_cast<float>(f), 1e-3);
    EXPECT_NEAR(lm.y_px[67], 33.0f, 1e-3);
    EXPECT_EQ(std::isnan(lm.x_px[3]), f == 1);
    EXPECT_EQ(std::isnan(lm.y_px[7]), f == 3);
  }
  EXPECT_EQ(src.Next(&lm, &why), FrameResult::kEnd);
}

FapConfig TestFap() {
  // Distances: ES 60, ENS 40, MNS 20, MW 50, IRISD 10 (model units).
  FapConfig cfg;
  cfg.name = "test run";
  cfg.frame_rate = 25;
  cfg.fdp.p3_5[0] = 30;
  cfg.fdp.p3_5[1] = 40;
  cfg.fdp.p3_6[0] = -30;
  cfg.fdp.p3_6[1] = 40;
  cfg.fdp.p9_15[1] = 0;
  cfg.fdp.p2_2[1] = -20;
  cfg.fdp.p8_3[0] = 25;
  cfg.fdp.p8_4[0] = -25;
  cfg.fdp.p3_1[1] = 45;
  cfg.fdp.p3_3[1] = 35;
  return cfg;
}

TEST(FapUnits, FromFdpPoints) {
  FapUnits u;
  ASSERT_TRUE(FapUnitsFromFdp(TestFap().fdp, &u).ok());
  EXPECT_FLOAT_EQ(u.es, 60.0f / 1024);
  EXPECT_FLOAT_EQ(u.ens, 40.0f / 1024);
  EXPECT_FLOAT_EQ(u.mns, 20.0f / 1024);
  EXPECT_FLOAT_EQ(u.mw, 50.0f / 1024);
  EXPECT_FLOAT_EQ(u.irisd, 10.0f / 1024);
  FdpPoints bad = TestFap().fdp;
  bad.p8_4[0] = 25;  // zero mouth width
  Status st = FapUnitsFromFdp(bad, &u);
  EXPECT_NE(std::string(st.message()).find("MW"), std::string::npos) << st.message();
}

TEST_F(RecordsTest, FapFileFormatAndValues) {
  TestRig rig;
  FapConfig cfg = TestFap();
  float neutral[68 * 3] = {};
  cfg.neutral_points3d = neutral;
  const std::string path = File("out.fap");
  FapWriter w;
  ASSERT_TRUE(w.Open(path.c_str(), cfg).ok());
  // Frame 0: the deformed rig with known displacements (model units):
  //   chin (8) down 10        -> FAP 3  = 10 / (20/1024) = 512
  //   left outer corner (54) up 2 and out 5 -> FAP 59 = 102.4 -> 102, FAP 53 = 5/(50/1024) = 102.4
  //   -> 102 left inner brow (22) up 4 -> FAP 31 = 4 / (40/1024) = 102.4 -> 102 left upper lid (43,
  //   44) down 5 -> FAP 19 = 5 / (10/1024) = 512 yaw 10 deg -> FAP 49 = 10 * pi/180 * 1e5 =
  //   17453.29 -> 17453
  float deformed[68 * 3] = {};
  deformed[8 * 3 + 1] = -10;
  deformed[54 * 3 + 0] = 5;
  deformed[54 * 3 + 1] = 2;
  deformed[22 * 3 + 1] = 4;
  deformed[43 * 3 + 1] = -5;
  deformed[44 * 3 + 1] = -5;
  FaceState s = MakeState(rig, 0);
  s.valid = true;
  s.pose.yaw_deg = 10;
  s.pose.pitch_deg = 0;
  s.pose.roll_deg = -5;
  w.Write({&s, nullptr, deformed, 0});
  FaceState lost = MakeState(rig, 3);  // invalid frame
  ASSERT_FALSE(lost.valid);
  w.Write({&lost, nullptr, deformed, 0});
  w.Write({&s, nullptr, nullptr, 0});  // no 3D points this time
  ASSERT_TRUE(w.Close().ok());
  EXPECT_EQ(w.frames(), 3u);

  std::vector<std::string> lines = Lines(test::ReadFile(path));
  ASSERT_EQ(lines.size(), 1u + 2 * 3);
  std::istringstream header(lines[0]);
  std::string version, name;
  double rate;
  int count;
  header >> version >> name >> rate >> count;
  EXPECT_EQ(version, "2.1");
  EXPECT_EQ(name, "test_run");
  EXPECT_EQ(rate, 25);
  EXPECT_EQ(count, 3);
  auto parse = [&](int frame, std::vector<int>* mask, std::map<int, int>* values) {
    std::istringstream m(lines[1 + 2 * frame]), v(lines[2 + 2 * frame]);
    int x;
    mask->clear();
    while (m >> x) {
      ASSERT_TRUE(x == 0 || x == 1);
      mask->push_back(x);
    }
    ASSERT_EQ(mask->size(), 68u);
    int frame_no;
    ASSERT_TRUE(static_cast<bool>(v >> frame_no));
    EXPECT_EQ(frame_no, frame);
    values->clear();
    for (int fap = 1; fap <= 68; ++fap) {
      if ((*mask)[fap - 1] == 1) {
        ASSERT_TRUE(static_cast<bool>(v >> x)) << "missing value for FAP " << fap;
        (*values)[fap] = x;
      }
    }
    EXPECT_FALSE(static_cast<bool>(v >> x)) << "extra values on frame " << frame;
  };
  std::vector<int> mask;
  std::map<int, int> val;
  parse(0, &mask, &val);
  EXPECT_EQ(val.at(3), 512);
  EXPECT_EQ(val.at(59), 102);
  EXPECT_EQ(val.at(53), 102);
  EXPECT_EQ(val.at(31), 102);
  EXPECT_EQ(val.at(19), 512);
  EXPECT_EQ(val.at(49), 17453);
  EXPECT_EQ(val.at(50), -8727);  // -5 deg
  EXPECT_EQ(val.at(48), 0);
  EXPECT_EQ(val.at(32), 0);  // right brow did not move
  EXPECT_EQ(mask[0], 0);     // viseme
  EXPECT_EQ(mask[1], 0);     // expression
  parse(1, &mask, &val);
  EXPECT_TRUE(val.empty()) << "an invalid frame has an all-zero mask";
  parse(2, &mask, &val);
  EXPECT_EQ(val.size(), 5u) << "without 3D points: head rotation and the top eyelids";
  EXPECT_EQ(val.at(19), 256);  // eye closure left 0.25 * 1024
  EXPECT_EQ(val.at(20), 512);  // right 0.5
}

TEST_F(RecordsTest, WritersAllocateNothingPerFrame) {
  TestRig rig;
  CsvRecordWriter csv;
  ASSERT_TRUE(csv.Open(File("a.csv").c_str(), rig.names()).ok());
  LandmarkCsvWriter lmw;
  ASSERT_TRUE(lmw.Open(File("b.csv").c_str()).ok());
  FapWriter fap;
  FapConfig cfg = TestFap();
  float neutral[68 * 3] = {};
  cfg.neutral_points3d = neutral;
  ASSERT_TRUE(fap.Open(File("c.fap").c_str(), cfg).ok());
  FaceState s = MakeState(rig, 1);
  Landmarks lm = MakeLandmarks(1, true);
  ASSERT_TRUE(csv.Write(s).ok());  // header on the first frame
  uint64_t allocations;
  {
    myoface::test::AllocCounter counter;
    for (int n = 0; n < 300; ++n) {  // enough rows to flush the buffers a few times
      (void)csv.Write(s);
      lmw.Write(lm);
      fap.Write({&s, &lm, neutral, 0});
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(csv.Close().ok());
  EXPECT_TRUE(lmw.Close().ok());
  EXPECT_TRUE(fap.Close().ok());
}

}  // namespace
}  // namespace myoface::sinks
