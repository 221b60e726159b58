// Landmark files: iBUG .pts and the CSV sequence format, including every error path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "myoface/platform/input/landmark_csv.h"
#include "myoface/platform/input/landmark_pts.h"
#include "test_files.h"

namespace myoface::platform {
namespace {

std::string Pts(int n, int listed, bool close = true) {
  std::string s = "version: 1\nn_points:  " + std::to_string(n) + "\n{\n";
  for (int i = 0; i < listed; ++i)
    s += std::to_string(100 + i) + ".5 " + std::to_string(200 + 2 * i) + "\n";
  if (close) s += "}\n";
  return s;
}

TEST(Pts, ReadsThe300WLayout) {
  const std::string dir = test::ScratchDir("pts");
  test::WriteText(dir + "/a.pts", Pts(68, 68));
  Landmarks lm;
  ASSERT_TRUE(ReadPts((dir + "/a.pts").c_str(), &lm).ok());
  EXPECT_EQ(lm.count, 68);
  EXPECT_TRUE(lm.success);
  EXPECT_FLOAT_EQ(lm.x_px[0], 100.5f);
  EXPECT_FLOAT_EQ(lm.y_px[67], 200 + 2 * 67);
  EXPECT_FLOAT_EQ(lm.confidence[10], 1.0f);
  // 300-W counts from 1: the offset moves points to a 0-based origin.
  ASSERT_TRUE(ReadPts((dir + "/a.pts").c_str(), &lm, -1.0f).ok());
  EXPECT_FLOAT_EQ(lm.x_px[0], 99.5f);
}

TEST(Pts, WriteThenReadRoundTrips) {
  const std::string dir = test::ScratchDir("ptsrt");
  Landmarks lm;
  lm.count = 68;
  for (int i = 0; i < 68; ++i) {
    lm.x_px[i] = 10.125f + i;
    lm.y_px[i] = 300.5f - i;
  }
  ASSERT_TRUE(WritePts((dir + "/o.pts").c_str(), lm).ok());
  Landmarks back;
  ASSERT_TRUE(ReadPts((dir + "/o.pts").c_str(), &back).ok());
  ASSERT_EQ(back.count, 68);
  for (int i = 0; i < 68; ++i) {
    EXPECT_NEAR(back.x_px[i], lm.x_px[i], 1e-3);
    EXPECT_NEAR(back.y_px[i], lm.y_px[i], 1e-3);
  }
  lm.x_px[5] = std::nanf("");
  const Status st = WritePts((dir + "/m.pts").c_str(), lm);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "point 5"), nullptr) << st.message();
}

TEST(Pts, ErrorsNameFileAndLine) {
  const std::string dir = test::ScratchDir("ptsbad");
  struct Case {
    std::string text;
    const char* expect;
  };
  const Case cases[] = {
      {Pts(68, 67), ":71: 67 points listed, n_points says 68"},
      {Pts(68, 68, false), "ends before the closing"},
      {"version: 1\nn_points: 0\n{\n}\n", ":2: n_points must be 1..128"},
      {"version: 1\nn_points: 2\n{\n1 2\n3 x\n}\n", ":5: point 1 must be two finite numbers"},
      {"version: 1\nn_points: 1\n{\n1 2\n3 4\n}\n", ":5: more points than n_points"},
      {"version: 1\n{\n1 2\n}\n", ":2: '{' before the n_points line"},
      {"hello\n", ":1: unexpected line"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = dir + "/bad" + std::to_string(i++) + ".pts";
    test::WriteText(path, c.text);
    Landmarks lm;
    const Status st = ReadPts(path.c_str(), &lm);
    EXPECT_EQ(st.code(), StatusCode::kParseError) << c.expect;
    EXPECT_NE(std::strstr(st.message(), c.expect), nullptr) << st.message();
    EXPECT_NE(std::strstr(st.message(), path.c_str()), nullptr) << st.message();
  }
  Landmarks lm;
  EXPECT_EQ(ReadPts("/nonexistent.pts", &lm).code(), StatusCode::kNotFound);
}

const char kCsv[] =
    "frame,x0,y0,x1,y1,x2,y2\n"
    "0,1,2,3,4,5,6\n"
    "2,1.5,,nan,4,5,6\n"
    "\n"
    "3,,,,,,\n";

TEST(LandmarkCsv, ReadsRowsWithMissingPoints) {
  const std::string dir = test::ScratchDir("csv");
  test::WriteText(dir + "/l.csv", kCsv);
  LandmarkCsvSource src(dir + "/l.csv");
  ASSERT_TRUE(src.Open().ok());
  EXPECT_EQ(src.point_count(), 3);
  Landmarks lm;
  Status why;
  ASSERT_EQ(src.Next(&lm, &why), FrameResult::kFrame) << why.message();
  EXPECT_EQ(lm.frame, 0u);
  EXPECT_EQ(lm.count, 3);
  EXPECT_TRUE(lm.success);
  EXPECT_FLOAT_EQ(lm.x_px[2], 5);
  EXPECT_FLOAT_EQ(lm.y_px[2], 6);
  ASSERT_EQ(src.Next(&lm, &why), FrameResult::kFrame) << why.message();
  EXPECT_EQ(lm.frame, 2u);
  EXPECT_TRUE(std::isnan(lm.x_px[0]));  // y empty -> the whole point is missing
  EXPECT_EQ(lm.confidence[0], 0.0f);
  EXPECT_TRUE(std::isnan(lm.x_px[1]));  // x nan
  EXPECT_FLOAT_EQ(lm.confidence[2], 1.0f);
  EXPECT_TRUE(lm.success);
  ASSERT_EQ(src.Next(&lm, &why), FrameResult::kFrame) << why.message();  // blank line skipped
  EXPECT_EQ(lm.frame, 3u);
  EXPECT_FALSE(lm.success);  // all missing
  EXPECT_EQ(src.Next(&lm, &why), FrameResult::kEnd);
}

TEST(LandmarkCsv, BadRowsAreSkippedWithLineNumbersAndReadingGoesOn) {
  const std::string dir = test::ScratchDir("csvbad");
  test::WriteText(dir + "/b.csv",
                  "frame,x0,y0\n"
                  "0,1,2\n"
                  "1,1\n"      // line 3: too few values
                  "2,1,2,3\n"  // line 4: too many
                  "3,abc,2\n"  // line 5: not a number
                  "4,inf,2\n"  // line 6: not finite
                  "4,1e9,2\n"  // line 7: out of bounds
                  "x,1,2\n"    // line 8: bad frame
                  "0,1,2\n"    // line 9: frame goes back
                  "9,7,8\n");
  LandmarkCsvSource src(dir + "/b.csv");
  ASSERT_TRUE(src.Open().ok());
  Landmarks lm;
  Status why;
  ASSERT_EQ(src.Next(&lm, &why), FrameResult::kFrame);
  const char* expected[] = {":3: 1 values, the header has 2",
                            ":4: 3 values, the header has 2",
                            ":5: column 2 (x0) is not a number",
                            ":6: column 2 (x0)",
                            ":7: column 2 (x0)",
                            ":8: the frame column",
                            ":9: frame 0 does not follow frame 0"};
  for (const char* e : expected) {
    ASSERT_EQ(src.Next(&lm, &why), FrameResult::kSkipped) << e;
    EXPECT_NE(std::strstr(why.message(), e), nullptr) << why.message();
    EXPECT_NE(std::strstr(why.message(), "b.csv"), nullptr) << why.message();
  }
  ASSERT_EQ(src.Next(&lm, &why), FrameResult::kFrame);
  EXPECT_EQ(lm.frame, 9u);
  EXPECT_FLOAT_EQ(lm.x_px[0], 7);
  EXPECT_EQ(src.Next(&lm, &why), FrameResult::kEnd);
}

TEST(LandmarkCsv, BadHeaders) {
  const std::string dir = test::ScratchDir("csvhdr");
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"", ":1: empty file"},
      {"time,x0,y0\n", "must start with 'frame,x0,y0'"},
      {"frame,x0,y1\n", "column 3 should be 'y0', got 'y1'"},
      {"frame,x0\n", "needs pairs"},
      {"frame\n", "needs pairs"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = dir + "/h" + std::to_string(i++) + ".csv";
    test::WriteText(path, c.text);
    LandmarkCsvSource src(path);
    const Status st = src.Open();
    EXPECT_FALSE(st.ok()) << c.text;
    EXPECT_NE(std::strstr(st.message(), c.expect), nullptr) << st.message();
  }
  std::string big = "frame";
  for (int p = 0; p <= kMaxLandmarks; ++p)
    big += ",x" + std::to_string(p) + ",y" + std::to_string(p);
  test::WriteText(dir + "/big.csv", big + "\n");
  LandmarkCsvSource src(dir + "/big.csv");
  EXPECT_EQ(src.Open().code(), StatusCode::kOutOfMemory);
  LandmarkCsvSource missing("/nonexistent.csv");
  EXPECT_EQ(missing.Open().code(), StatusCode::kNotFound);
}

TEST(LandmarkFileDetector, ReturnsTheRowOfEachFrame) {
  const std::string dir = test::ScratchDir("det");
  test::WriteText(dir + "/l.csv", kCsv);
  LandmarkFileDetector det(dir + "/l.csv");
  ASSERT_TRUE(det.Init(640, 480).ok());
  GrayView frame;
  frame.width = 640;
  frame.height = 480;
  Landmarks lm;
  const bool expect_success[] = {true, false, true, false, false};  // frames 0..4
  for (int f = 0; f < 5; ++f) {
    frame.frame = static_cast<uint64_t>(f);
    ASSERT_TRUE(det.Detect(frame, &lm).ok());
    EXPECT_EQ(lm.success, expect_success[f]) << "frame " << f;
    EXPECT_EQ(lm.frame, static_cast<uint64_t>(f));
    EXPECT_EQ(lm.image_width, 640);
  }
}

}  // namespace
}  // namespace myoface::platform
