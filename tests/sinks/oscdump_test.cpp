// An independent OSC implementation (liblo's oscdump, Debian liblo-tools) receives our
// `myoface` and `vmc` streams on loopback. Its text output is parsed and every address,
// type tag and value is compared with the FaceStates that were sent.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/platform/sinks/udp_stream_sink.h"
#include "sink_test_util.h"

namespace myoface::sinks {
namespace {

using test::MakeLandmarks;
using test::MakeState;
using test::TestRig;

/// One oscdump line: "<sec>.<frac> <address> <typetags> <arg> <arg> ...".
struct DumpLine {
  std::string timetag, address, tags;
  std::vector<std::string> args;
};

DumpLine ParseLine(const std::string& line) {
  DumpLine d;
  std::vector<std::string> tok = test::Split(line, ' ');
  if (tok.size() >= 2) {
    d.timetag = tok[0];
    d.address = tok[1];
  }
  // A message without arguments prints no type tag field.
  if (tok.size() >= 3) d.tags = tok[2];
  for (size_t i = 3; i < tok.size(); ++i) d.args.push_back(tok[i]);
  return d;
}

double Num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

/// oscdump prints floats with %f (6 decimals): compare to that resolution.
void ExpectFloatArg(const std::string& arg, double expected, const std::string& what) {
  EXPECT_NEAR(Num(arg), expected, 1e-6 + 1e-6 * std::fabs(expected))
      << what << " printed as " << arg;
}

std::string OscdumpOrSkip() {
#ifdef MYOFACE_OSCDUMP
  return MYOFACE_OSCDUMP;
#else
  return "";
#endif
}

class OscdumpTest : public ::testing::Test {
 protected:
  void SetUp() override {
    exe_ = OscdumpOrSkip();
    if (exe_.empty()) GTEST_SKIP() << "oscdump (liblo-tools) not installed";
    port_ = test::FreeUdpPort();
    ASSERT_TRUE(dump_.Start({exe_, "-L", std::to_string(port_)}));
    ASSERT_TRUE(test::WaitUntilUdpBound(port_, 10.0))
        << "oscdump did not bind port " << port_ << ": " << dump_.err();
  }
  std::string exe_;
  uint16_t port_ = 0;
  test::Child dump_;
};

// --normalised-contractions: liblo reads /myoface/muscles as c / far bound, the bound of
// larger magnitude of each range (a negative one included), and the frame's flags carry 32.
TEST_F(OscdumpTest, NormalisedContractionsAreEachOverTheFarBoundOfItsRange) {
  TestRig rig;
  StreamNames names = rig.names();
  std::vector<float> lo(static_cast<size_t>(names.num_muscles)), hi(lo.size()), far(lo.size());
  for (size_t i = 0; i < lo.size(); ++i) {
    // Alternate: [0, 2 + i] (far = hi), [-(3 + i), 1] (far = lo, negative).
    lo[i] = i % 2 == 0 ? 0.0f : -(3.0f + static_cast<float>(i));
    hi[i] = i % 2 == 0 ? 2.0f + static_cast<float>(i) : 1.0f;
    far[i] = i % 2 == 0 ? hi[i] : lo[i];
  }
  names.muscle_range_lo = lo.data();
  names.muscle_range_hi = hi.data();
  UdpSinkConfig cfg;
  cfg.protocol = Protocol::kMyoface;
  const std::string dest = "127.0.0.1:" + std::to_string(port_);
  cfg.destination = dest.c_str();
  cfg.encoder.names_every_n_frames = 0;
  cfg.encoder.normalised_contractions = true;
  UdpStreamSink sink;
  ASSERT_TRUE(sink.Init(cfg, names, nullptr).ok());
  const FaceState s = MakeState(rig, 1);
  ASSERT_TRUE(sink.Send({&s, nullptr, nullptr, 1.7e9}).ok());
  std::vector<std::string> lines = dump_.ReadLines(4 + 8, 10.0);  // names, then the main bundle
  bool muscles = false, frame = false;
  for (const std::string& line : lines) {
    const DumpLine d = ParseLine(line);
    if (d.address == "/myoface/frame") {
      frame = true;
      EXPECT_NE(std::atoi(d.args[4].c_str()) & 32, 0) << line;
    }
    if (d.address != "/myoface/muscles") continue;
    muscles = true;
    ASSERT_EQ(d.args.size(), lo.size()) << line;
    for (size_t i = 0; i < lo.size(); ++i)
      ExpectFloatArg(d.args[i], s.contraction[i] / far[i], "muscle " + std::to_string(i));
  }
  EXPECT_TRUE(frame && muscles) << "oscdump stderr: " << dump_.err();
  // Without the ranges the option is refused at Init, not streamed wrong.
  UdpStreamSink bare;
  EXPECT_FALSE(bare.Init(cfg, rig.names(), nullptr).ok());
}

TEST_F(OscdumpTest, MyofaceStreamMatchesTheFramesSent) {
  TestRig rig;
  UdpSinkConfig cfg;
  cfg.protocol = Protocol::kMyoface;
  const std::string dest = "127.0.0.1:" + std::to_string(port_);
  cfg.destination = dest.c_str();
  cfg.encoder.names_every_n_frames = 0;  // names on the first frame only
  cfg.encoder.send_landmarks = true;
  UdpStreamSink sink;
  ASSERT_TRUE(sink.Init(cfg, rig.names(), nullptr).ok());
  constexpr int kFrames = 4;
  std::vector<FaceState> sent;
  for (int n = 0; n < kFrames; ++n) {
    sent.push_back(MakeState(rig, n));
    Landmarks lm = MakeLandmarks(n);
    ASSERT_TRUE(sink.Send({&sent.back(), &lm, nullptr, 1.7e9 + 0.25 * n}).ok());
  }
  EXPECT_EQ(sink.stats().total_errors(), 0u);
  // Frame 0: 2 name bundles (2 messages each); every frame: main (8) + landmarks (2).
  const size_t expected_lines = 4 + kFrames * 10;
  std::vector<std::string> lines = dump_.ReadLines(expected_lines, 10.0);
  ASSERT_EQ(lines.size(), expected_lines) << "oscdump stderr: " << dump_.err();

  int frame = -1, main_bundles = 0, landmark_msgs = 0;
  std::map<std::string, int> seen;
  for (const std::string& line : lines) {
    DumpLine d = ParseLine(line);
    ++seen[d.address];
    if (d.address == "/myoface/frame") {
      ASSERT_EQ(d.tags, "iidiii") << line;
      frame = std::atoi(d.args[1].c_str());
      ASSERT_GE(frame, 0);
      ASSERT_LT(frame, kFrames);
      const FaceState& s = sent[frame];
      EXPECT_EQ(std::atoi(d.args[0].c_str()), frame) << "sequence";
      ExpectFloatArg(d.args[2], s.time_s, "time");
      EXPECT_EQ(std::atoi(d.args[3].c_str()), s.valid ? 1 : 0) << line;
      // Timetag: NTP seconds (Unix + 2 208 988 800) in hex, then the fraction.
      char sec[16];
      std::snprintf(sec, sizeof sec, "%08x", static_cast<unsigned>(1700000000ull + 2208988800ull));
      EXPECT_EQ(d.timetag.substr(0, 8), sec) << line;
      continue;
    }
    ASSERT_GE(frame, 0) << "message before any /myoface/frame: " << line;
    const FaceState& s = sent[frame];
    if (d.address == "/myoface/pose") {
      ASSERT_EQ(d.tags, std::string(11, 'f')) << line;
      const double pose[11] = {s.pose.yaw_deg,      s.pose.pitch_deg,    s.pose.roll_deg,
                               s.pose.tx_px,        s.pose.ty_px,        s.pose.scale,
                               s.pose.quat_wxyz[0], s.pose.quat_wxyz[1], s.pose.quat_wxyz[2],
                               s.pose.quat_wxyz[3], s.residual_px};
      for (int i = 0; i < 11; ++i) ExpectFloatArg(d.args[i], pose[i], "pose " + std::to_string(i));
      ++main_bundles;
    } else if (d.address == "/myoface/muscles") {
      ASSERT_EQ(d.tags, "fffff") << line;
      for (int i = 0; i < 5; ++i)
        ExpectFloatArg(d.args[i], s.contraction[i], "muscle " + std::to_string(i));
    } else if (d.address == "/myoface/expression") {
      ASSERT_EQ(d.tags, "fffffffffsf") << line;
      for (int i = 0; i < 9; ++i)
        ExpectFloatArg(d.args[i], s.expression_weight[i], "expression weight");
      EXPECT_EQ(d.args[9], "\"happiness\"");
      ExpectFloatArg(d.args[10], 0.75, "top confidence");
    } else if (d.address == "/myoface/au") {
      ASSERT_EQ(d.tags, "ifififififififif") << line;
      for (int i = 0; i < 8; ++i) {
        EXPECT_EQ(std::atoi(d.args[2 * i].c_str()), rig.aus[i]);
        ExpectFloatArg(d.args[2 * i + 1], s.au_intensity[i], "AU intensity");
      }
    } else if (d.address == "/myoface/eyes_jaw") {
      ASSERT_EQ(d.tags, "fff") << line;
      ExpectFloatArg(d.args[0], 0.25, "eye closure left");
      ExpectFloatArg(d.args[1], 0.5, "eye closure right");
      ExpectFloatArg(d.args[2], 0.375, "jaw");
    } else if (d.address == "/myoface/eyes") {
      ASSERT_EQ(d.tags, "fifffiff") << line;
      const EyeState* eyes[2] = {&s.eye_left, &s.eye_right};
      for (int e = 0; e < 2; ++e) {
        ExpectFloatArg(d.args[4 * e], eyes[e]->openness, "eye openness");
        EXPECT_EQ(std::atoi(d.args[4 * e + 1].c_str()), eyes[e]->gaze_valid ? 1 : 0) << line;
        ExpectFloatArg(d.args[4 * e + 2], eyes[e]->gaze_valid ? eyes[e]->gaze_yaw_deg : 0.0,
                       "gaze yaw");
        ExpectFloatArg(d.args[4 * e + 3], eyes[e]->gaze_valid ? eyes[e]->gaze_pitch_deg : 0.0,
                       "gaze pitch");
      }
    } else if (d.address == "/myoface/arkit") {
      ASSERT_EQ(d.tags, std::string(52, 'f')) << line;
      // ARKit order: eyeBlinkLeft first, jawOpen 18th (index 17); closures 0.25 / 0.5.
      ExpectFloatArg(d.args[0], 0.25, "eyeBlinkLeft");
      ExpectFloatArg(d.args[7], 0.5, "eyeBlinkRight");
      ExpectFloatArg(d.args[17], 0.375, "jawOpen");
      ExpectFloatArg(d.args[51], 0.0, "tongueOut (not estimated)");
    } else if (d.address == "/myoface/muscle_names") {
      ASSERT_EQ(d.tags, "iisssss") << line;
      EXPECT_EQ(d.args[0], "0");
      EXPECT_EQ(d.args[1], "5");
      for (int i = 0; i < 5; ++i)
        EXPECT_EQ(d.args[2 + i], std::string("\"") + rig.muscles[i] + "\"");
    } else if (d.address == "/myoface/expression_names") {
      ASSERT_EQ(d.tags, "ii" + std::string(9, 's')) << line;
      EXPECT_EQ(d.args[2 + 8], "\"jaw_open\"");
    } else if (d.address == "/myoface/landmarks") {
      ASSERT_EQ(d.tags, "ii" + std::string(68 * 3, 'f')) << line;
      Landmarks lm = MakeLandmarks(frame);
      for (int k = 0; k < 68; ++k) {
        ExpectFloatArg(d.args[2 + 3 * k], lm.x_px[k], "landmark x");
        ExpectFloatArg(d.args[3 + 3 * k], lm.y_px[k], "landmark y");
        ExpectFloatArg(d.args[4 + 3 * k], lm.confidence[k], "landmark confidence");
      }
      ++landmark_msgs;
    } else {
      ADD_FAILURE() << "unexpected address: " << line;
    }
  }
  EXPECT_EQ(main_bundles, kFrames);
  EXPECT_EQ(landmark_msgs, kFrames);
  EXPECT_EQ(seen["/myoface/muscle_names"], 1);
  EXPECT_EQ(seen["/myoface/frame"], 2 + 2 * kFrames);
}

TEST_F(OscdumpTest, VmcStreamMatchesTheFramesSent) {
  TestRig rig;
  UdpSinkConfig cfg;
  cfg.protocol = Protocol::kVmc;
  const std::string dest = "127.0.0.1:" + std::to_string(port_);
  cfg.destination = dest.c_str();
  UdpStreamSink sink;
  ASSERT_TRUE(sink.Init(cfg, rig.names(), nullptr).ok());
  // Values chosen so the documented mapping gives round numbers (computed by hand):
  // jaw 0.4, AU20 0.5, AU12 0.2, no pucker -> wide 0.5, round 0:
  // A = 0.4 * 0.5 = 0.2, I = 0.5 * 0.6 = 0.3, U = 0, E = 0.5 * 0.4 = 0.2, O = 0.
  FaceState s = MakeState(rig, 0);
  s.valid = true;
  s.jaw_open = 0.4f;
  for (int i = 0; i < s.num_action_units; ++i) s.au_intensity[i] = 0;
  s.au_intensity[3] = 0.2f;  // AU12
  s.au_intensity[6] = 0.5f;  // AU20
  // yaw 30 deg in the solver's convention: R = F * Ry(30), F = 180 deg about x, so
  // q = (0, 1, 0, 0) * (cos 15, 0, sin 15, 0) = (0, cos 15, 0, sin 15) (w, x, y, z).
  s.pose.quat_wxyz[0] = 0.0f;
  s.pose.quat_wxyz[1] = 0.965926f;
  s.pose.quat_wxyz[2] = 0.0f;
  s.pose.quat_wxyz[3] = 0.258819f;
  s.pose.scale = 2.0f;
  s.pose.tx_px = 420.0f;  // 100 px right of the centre of 640x480 -> 50 mm -> 0.05 m
  s.pose.ty_px = 200.0f;  // 40 px above the centre -> +0.02 m (y up)
  Landmarks lm = MakeLandmarks(0);
  ASSERT_TRUE(sink.Send({&s, &lm, nullptr, 1.7e9 + 0.5}).ok());
  s.valid = false;
  ASSERT_TRUE(sink.Send({&s, &lm, nullptr, 1.7e9 + 0.5}).ok());

  const size_t per_frame = 1 + 1 + 1 + 16 + 1;
  std::vector<std::string> lines = dump_.ReadLines(2 * per_frame, 10.0);
  ASSERT_EQ(lines.size(), 2 * per_frame) << dump_.err();
  const std::map<std::string, double> blend = {
      {"Joy", 0.625}, {"Angry", 0},    {"Sorrow", 0},   {"Fun", 0},
      {"A", 0.2},     {"I", 0.3},      {"U", 0},        {"E", 0.2},
      {"O", 0},       {"Blink", 0.25}, {"Blink_L", 0},  {"Blink_R", 0.25},
      {"LookUp", 0},  {"LookDown", 0}, {"LookLeft", 0}, {"LookRight", 0}};
  for (int f = 0; f < 2; ++f) {
    std::vector<DumpLine> d;
    for (size_t i = 0; i < per_frame; ++i) d.push_back(ParseLine(lines[f * per_frame + i]));
    // Timetag 1.7e9 + 0.5 s Unix: NTP seconds in hex, fraction 0x80000000.
    char tt[32];
    std::snprintf(tt, sizeof tt, "%08x.80000000",
                  static_cast<unsigned>(1700000000ull + 2208988800ull));
    EXPECT_EQ(d[0].timetag, tt);
    ASSERT_EQ(d[0].address, "/VMC/Ext/OK");
    ASSERT_EQ(d[0].tags, "iiii");
    EXPECT_EQ(d[0].args[0], "1");
    EXPECT_EQ(d[0].args[1], "3");                 // calibrated
    EXPECT_EQ(d[0].args[3], f == 0 ? "1" : "0");  // tracking status follows valid
    ASSERT_EQ(d[1].address, "/VMC/Ext/T");
    ASSERT_EQ(d[1].tags, "f");
    ExpectFloatArg(d[1].args[0], 0.5, "time");
    ASSERT_EQ(d[2].address, "/VMC/Ext/Bone/Pos");
    ASSERT_EQ(d[2].tags, "sfffffff");
    EXPECT_EQ(d[2].args[0], "\"Head\"");
    // The head stays on the neck: its local position is the avatar's neck-to-head offset
    // (EncoderOptions default), not the face's image position.
    ExpectFloatArg(d[2].args[1], 0.0, "head x");
    ExpectFloatArg(d[2].args[2], 0.1, "head y");
    ExpectFloatArg(d[2].args[3], 0.0, "head z");
    // The subject turns 30 deg to their left: the avatar (Unity, facing +z) turns to its
    // left, -30 deg about +y: (x, y, z, w) = (0, -sin 15, 0, cos 15).
    ExpectFloatArg(d[2].args[4], 0.0, "qx");
    ExpectFloatArg(d[2].args[5], -0.258819, "qy");
    ExpectFloatArg(d[2].args[6], 0.0, "qz");
    ExpectFloatArg(d[2].args[7], 0.965926, "qw");
    for (int i = 0; i < 16; ++i) {
      const DumpLine& b = d[3 + i];
      ASSERT_EQ(b.address, "/VMC/Ext/Blend/Val");
      ASSERT_EQ(b.tags, "sf");
      std::string name = b.args[0].substr(1, b.args[0].size() - 2);
      ASSERT_TRUE(blend.count(name)) << name;
      ExpectFloatArg(b.args[1], blend.at(name), name);
    }
    EXPECT_EQ(d[19].address, "/VMC/Ext/Blend/Apply");
  }
}

}  // namespace
}  // namespace myoface::sinks
