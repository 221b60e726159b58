// OpenSeeFace packets checked by a decoder written here from the field table (offsets
// added up by hand), not by the project's own reader. What receivers make of the fields
// is checked in openseeface_receiver_test.cpp.
#include <cmath>
#include <cstring>
#include <memory>

#include <gtest/gtest.h>

#include "myoface/platform/sinks/openseeface_encoder.h"
#include "myoface/platform/sinks/udp_receiver.h"
#include "myoface/platform/sinks/udp_stream_sink.h"
#include "sink_test_util.h"

namespace myoface::sinks {
namespace {

using test::MakeLandmarks;
using test::MakeState;
using test::TestRig;

// Field table: f64 time | i32 id | f32 w, h | f32 right eye open | f32 left eye open |
// u8 success | f32 pnp error | 4 f32 quaternion | 3 f32 euler | 3 f32 translation |
// 68 f32 confidence | 68 x (f32 y, f32 x) | 70 x (f32 x, -y, -z) | 14 f32 features.
constexpr size_t kTime = 0, kId = 8, kWidth = 12, kHeight = 16, kRightEye = 20, kLeftEye = 24,
                 kSuccess = 28, kPnp = 29, kQuat = 33, kEuler = 49, kTrans = 61, kConf = 73,
                 kLms = 345, kPts = 889, kFeatures = 1729, kEnd = 1785;
static_assert(kQuat + 16 == kEuler && kEuler + 12 == kTrans && kTrans + 12 == kConf &&
                  kConf + 68 * 4 == kLms && kLms + 68 * 8 == kPts && kPts + 70 * 12 == kFeatures &&
                  kFeatures + 14 * 4 == kEnd,
              "field table arithmetic");

float F32(const uint8_t* p, size_t off) {
  uint32_t v = uint32_t{p[off]} | uint32_t{p[off + 1]} << 8 | uint32_t{p[off + 2]} << 16 |
               uint32_t{p[off + 3]} << 24;
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}
double F64(const uint8_t* p, size_t off) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= uint64_t{p[off + i]} << (8 * i);
  double d;
  std::memcpy(&d, &v, 8);
  return d;
}
int32_t I32(const uint8_t* p, size_t off) {
  float f = F32(p, off);
  int32_t i;
  std::memcpy(&i, &f, 4);
  return i;
}

TEST(OpenSeeFace, PacketFieldsMatchTheStateSent) {
  TestRig rig;
  FaceState s = MakeState(rig, 1);
  // 90 degrees about y (camera frame): R maps (x, y, z) to (z, y, -x).
  const float c = std::sqrt(0.5f);
  s.pose.quat_wxyz[0] = c;
  s.pose.quat_wxyz[1] = 0;
  s.pose.quat_wxyz[2] = c;
  s.pose.quat_wxyz[3] = 0;
  s.pose.scale = 4.0f;
  s.pose.tx_px = 400.0f;
  s.pose.ty_px = 200.0f;
  for (int i = 0; i < s.num_action_units; ++i) s.au_intensity[i] = 0;
  s.au_intensity[0] = 0.5f;    // AU1
  s.au_intensity[2] = 0.25f;   // AU4
  s.au_intensity[3] = 0.75f;   // AU12
  s.au_intensity[4] = 0.25f;   // AU15
  s.au_intensity[5] = 0.5f;    // AU18
  s.au_intensity[6] = 0.125f;  // AU20
  Landmarks lm = MakeLandmarks(1, true);
  float pts[68 * 3];
  for (int k = 0; k < 68; ++k) {
    pts[k * 3 + 0] = static_cast<float>(k);
    pts[k * 3 + 1] = 100.0f + static_cast<float>(k);
    pts[k * 3 + 2] = -static_cast<float>(2 * k);
  }
  OpenSeeFaceEncoder enc;
  ASSERT_TRUE(enc.Init(rig.names(), EncoderOptions{}).ok());
  auto batch = std::make_unique<DatagramBatch>();
  ASSERT_TRUE(enc.Encode({&s, &lm, pts, 0}, batch.get()).ok());
  ASSERT_EQ(batch->count, 1);
  ASSERT_EQ(batch->size[0], kEnd);
  const uint8_t* p = batch->data[0];

  EXPECT_DOUBLE_EQ(F64(p, kTime), s.time_s) << "no wall clock given: the source clock";
  EXPECT_EQ(I32(p, kId), 0);
  EXPECT_EQ(F32(p, kWidth), 640.0f);
  EXPECT_EQ(F32(p, kHeight), 480.0f);
  EXPECT_FLOAT_EQ(F32(p, kRightEye), 0.5f);  // 1 - closure right (0.5)
  EXPECT_FLOAT_EQ(F32(p, kLeftEye), 0.75f);  // 1 - closure left (0.25)
  EXPECT_EQ(p[kSuccess], 1);
  EXPECT_FLOAT_EQ(F32(p, kPnp), 1.75f);
  // A unit quaternion (its frame is checked against OpenSee.cs in openseeface_receiver_test).
  float qn = 0;
  for (int i = 0; i < 4; ++i) qn += F32(p, kQuat + 4 * i) * F32(p, kQuat + 4 * i);
  EXPECT_NEAR(qn, 1.0f, 1e-5f);
  // OpenSeeFace's 66 points in its order (iBUG without 60 and 64), column first; the
  // pupils 66/67 (not found here) are its fallback (0, 0) with confidence 0.
  const int osf_to_ibug[66] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15, 16,
                               17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33,
                               34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 49, 50, 51,
                               52, 53, 55, 56, 57, 58, 59, 48, 61, 62, 63, 54, 65, 66, 67};
  for (int k = 0; k < 68; ++k) {
    const int i = k < 66 ? osf_to_ibug[k] : -1;
    const bool missing = i == 5 || i < 0;
    EXPECT_FLOAT_EQ(F32(p, kConf + 4 * k), missing ? 0.0f : lm.confidence[i]) << k;
    EXPECT_FLOAT_EQ(F32(p, kLms + 8 * k), missing ? 0.0f : lm.x_px[i])
        << "column first, point " << k;
    EXPECT_FLOAT_EQ(F32(p, kLms + 8 * k + 4), missing ? 0.0f : lm.y_px[i]) << k;
  }
  // These points have no face's shape (the nose bridge does not descend): no 3D points.
  for (int k = 0; k < 70 * 3; ++k) EXPECT_EQ(F32(p, kPts + 4 * k), 0.0f) << k;
  // Features from the AUs (this rig has no muscle ranges), OpenSeeFace's conventions:
  // eyes 0 usual .. -1 closed; steepness inner-up minus outer-up minus AU4.
  const float expected_features[14] = {
      -0.25f, -0.5f,          // eye_l, eye_r: open - 1
      0.25f,  0.25f,   0.0f,  // steepness AU1-AU2-AU4, updown max(AU1,AU2)-AU4, quirk
      0.25f,  0.25f,   0.0f, 0.5f, -0.375f,  // corner updown AU12-AU15, inout max(AU20,AU14)-AU18
      0.5f,   -0.375f,
      0.375f,  // mouth_open = jaw
      0.25f};  // mouth_wide = max(AU20, AU12) - AU18
  for (int i = 0; i < 14; ++i) {
    EXPECT_FLOAT_EQ(F32(p, kFeatures + 4 * i), expected_features[i]) << kOpenSeeFaceFeatureNames[i];
  }
}

TEST(OpenSeeFace, OwnDecoderAgreesAndRejectsBadSizes) {
  TestRig rig;
  FaceState s = MakeState(rig, 2);
  Landmarks lm = MakeLandmarks(2);
  OpenSeeFaceEncoder enc;
  ASSERT_TRUE(enc.Init(rig.names(), EncoderOptions{}).ok());
  auto batch = std::make_unique<DatagramBatch>();
  ASSERT_TRUE(enc.Encode({&s, &lm, nullptr, 0}, batch.get()).ok());
  auto faces = std::make_unique<OpenSeeFaceFace[]>(kOpenSeeFaceMaxFaces);
  int n = 0;
  ASSERT_TRUE(DecodeOpenSeeFace(batch->data[0], 1785, faces.get(), kOpenSeeFaceMaxFaces, &n).ok());
  ASSERT_EQ(n, 1);
  EXPECT_FLOAT_EQ(faces[0].features[kOsfMouthOpen], 0.375f);
  EXPECT_FLOAT_EQ(faces[0].landmark_x[10], lm.x_px[10]);
  for (size_t bad : {size_t{0}, size_t{1}, size_t{1784}, size_t{1786}}) {
    Status st = DecodeOpenSeeFace(batch->data[0], bad, faces.get(), kOpenSeeFaceMaxFaces, &n);
    EXPECT_EQ(st.code(), StatusCode::kParseError) << bad;
    EXPECT_EQ(n, 0);
  }
  uint8_t copy[1785];
  std::memcpy(copy, batch->data[0], 1785);
  copy[kSuccess] = 2;
  EXPECT_NE(
      std::string(DecodeOpenSeeFace(copy, 1785, faces.get(), 8, &n).message()).find("success"),
      std::string::npos);
  std::memcpy(copy, batch->data[0], 1785);
  const float nan = NAN;
  std::memcpy(copy + kFeatures + 4 * 3, &nan, 4);
  Status st = DecodeOpenSeeFace(copy, 1785, faces.get(), 8, &n);
  EXPECT_NE(std::string(st.message()).find("features[3]"), std::string::npos) << st.message();
}

TEST(OpenSeeFace, SentOverLoopbackAsOneDatagramPerFrame) {
  TestRig rig;
  UdpReceiver rx;
  ASSERT_TRUE(rx.Bind("127.0.0.1", 0).ok());
  UdpSinkConfig cfg;
  cfg.protocol = Protocol::kOpenSeeFace;
  const std::string dest = "127.0.0.1:" + std::to_string(rx.port());
  cfg.destination = dest.c_str();
  UdpStreamSink sink;
  ASSERT_TRUE(sink.Init(cfg, rig.names(), nullptr).ok());
  for (int n = 0; n < 3; ++n) {
    FaceState s = MakeState(rig, n);
    ASSERT_TRUE(sink.Send({&s, nullptr, nullptr, 0}).ok());
  }
  uint8_t buf[4096];
  for (int n = 0; n < 3; ++n) {
    size_t size = 0;
    ASSERT_EQ(rx.Receive(buf, sizeof buf, &size, 5000), ReceiveResult::kDatagram);
    ASSERT_EQ(size, kEnd);
    EXPECT_DOUBLE_EQ(F64(buf, kTime), 0.04 * n + 0.5);
  }
  EXPECT_EQ(sink.stats().datagrams_sent, 3u);
}

}  // namespace
}  // namespace myoface::sinks
