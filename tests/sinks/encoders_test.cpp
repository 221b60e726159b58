// Encoders: sizes under the MTU, splitting, myoface round trip through our decoder,
// no NaN/Inf on the wire, no allocation per frame.
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/platform/sinks/myoface_decoder.h"
#include "myoface/platform/sinks/myoface_encoder.h"
#include "myoface/platform/sinks/openseeface_encoder.h"
#include "myoface/platform/sinks/vmc_decoder.h"
#include "myoface/platform/sinks/vmc_encoder.h"
#include "sink_test_util.h"

namespace myoface::sinks {
namespace {

using test::MakeLandmarks;
using test::MakeState;
using test::TestRig;

/// True if some 4-byte-aligned word of the datagram is a NaN/Inf float bit pattern.
/// Valid without parsing: our ints are small, names are printable ASCII, and no byte
/// 0x7f/0xff exponent pattern can come from either.
bool HasNonFiniteWord(const uint8_t* d, size_t n) {
  for (size_t i = 0; i + 4 <= n; i += 4) {
    uint32_t be =
        (uint32_t{d[i]} << 24) | (uint32_t{d[i + 1]} << 16) | (uint32_t{d[i + 2]} << 8) | d[i + 3];
    if ((be & 0x7f800000u) == 0x7f800000u) return true;
  }
  return false;
}

TEST(MyofaceEncoder, FlagsSayWhichNeutralIsInUse) {
  // Bit 2 = calibrated, bit 16 = the automatic neutral, neither = the rig's neutral; the
  // decoder gives FaceState::neutral_source back from them.
  TestRig rig;
  MyofaceEncoder enc;
  ASSERT_TRUE(enc.Init(rig.names(), EncoderOptions()).ok());
  auto batch = std::make_unique<DatagramBatch>();
  MyofaceDecoder dec;
  auto d = std::make_unique<MyofaceDatagram>();
  const NeutralSource sources[3] = {NeutralSource::kModel, NeutralSource::kAutomatic,
                                    NeutralSource::kCalibrated};
  for (int n = 0; n < 3; ++n) {
    FaceState s = MakeState(rig, 4);
    s.neutral_source = sources[n];
    s.calibrated = sources[n] == NeutralSource::kCalibrated;
    StreamFrame f{&s, nullptr, nullptr, 0};
    ASSERT_TRUE(enc.Encode(f, batch.get()).ok());
    bool seen = false;
    for (int i = 0; i < batch->count; ++i) {
      ASSERT_TRUE(dec.Decode(batch->data[i], batch->size[i], d.get()).ok());
      if (!d->has_state) continue;
      seen = true;
      EXPECT_EQ((d->flags & schema::kFlagAutoNeutral) != 0, n == 1);
      EXPECT_EQ((d->flags & schema::kFlagCalibrated) != 0, n == 2);
      FaceState back;
      d->ToFaceState(&back, nullptr, 0);
      EXPECT_EQ(back.neutral_source, sources[n]);
    }
    EXPECT_TRUE(seen);
  }
}

TEST(MyofaceEncoder, RoundTripsThroughTheDecoder) {
  TestRig rig;
  MyofaceEncoder enc;
  EncoderOptions opt;
  opt.send_landmarks = true;
  ASSERT_TRUE(enc.Init(rig.names(), opt).ok());
  auto batch = std::make_unique<DatagramBatch>();
  MyofaceDecoder dec;
  auto d = std::make_unique<MyofaceDatagram>();
  FaceState s = MakeState(rig, 4);
  Landmarks lm = MakeLandmarks(4, true);
  StreamFrame f{&s, &lm, nullptr, 0};
  ASSERT_TRUE(enc.Encode(f, batch.get()).ok());
  // Frame 0: names (muscles, expressions), main bundle, one landmark bundle.
  ASSERT_EQ(batch->count, 4);
  bool got_state = false, got_landmarks = false;
  for (int i = 0; i < batch->count; ++i) {
    EXPECT_LE(batch->size[i], kSafeDatagramBytes);
    Status st = dec.Decode(batch->data[i], batch->size[i], d.get());
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(d->sequence, 0);
    EXPECT_EQ(d->frame, 4);
    EXPECT_DOUBLE_EQ(d->time_s, 0.04 * 4 + 0.5);
    EXPECT_EQ(d->success, s.valid);
    if (d->has_state) {
      got_state = true;
      EXPECT_FLOAT_EQ(d->pose[0], 12.0f);   // yaw
      EXPECT_FLOAT_EQ(d->pose[1], -4.25f);  // pitch
      EXPECT_FLOAT_EQ(d->pose[2], 1.5f);    // roll
      EXPECT_FLOAT_EQ(d->pose[3], 324.5f);  // tx
      EXPECT_FLOAT_EQ(d->pose[5], 2.5f);    // scale
      EXPECT_FLOAT_EQ(d->pose[10], 1.75f);  // residual
      ASSERT_EQ(d->num_muscles, 5);
      EXPECT_FLOAT_EQ(d->muscles[1], 0.01f * ((37 + 44) % 100));
      ASSERT_EQ(d->num_expressions, 9);
      EXPECT_FLOAT_EQ(d->expression_weights[1], 0.625f);
      EXPECT_STREQ(d->top_label, "happiness");
      EXPECT_FLOAT_EQ(d->top_confidence, 0.75f);
      ASSERT_EQ(d->num_action_units, 8);
      EXPECT_EQ(d->au_number[3], 12);
      EXPECT_FLOAT_EQ(d->au_intensity[3], 0.05f * ((9 + 4) % 20));
      EXPECT_FLOAT_EQ(d->eyes_jaw[2], 0.375f);
      EXPECT_TRUE(d->flags & schema::kFlagCalibrated);
      EXPECT_FALSE(d->flags & schema::kFlagAutoNeutral);
      EXPECT_FALSE(d->flags & schema::kFlagSanitised);
    }
    if (d->has_landmarks) {
      got_landmarks = true;
      EXPECT_EQ(d->landmark_total, 68);
      EXPECT_EQ(d->landmark_n, 68);
      EXPECT_FLOAT_EQ(d->landmark_x[10], 200.0f + 35.0f + 1.0f);
      EXPECT_FLOAT_EQ(d->landmark_y[10], 150.0f + 20.0f);
      EXPECT_FLOAT_EQ(d->landmark_conf[5], 0.0f);  // the missing point
      EXPECT_FLOAT_EQ(d->landmark_x[5], 0.0f);
    }
  }
  EXPECT_TRUE(got_state);
  EXPECT_TRUE(got_landmarks);
  ASSERT_TRUE(dec.names_complete());
  ASSERT_EQ(dec.num_muscle_names(), 5);
  EXPECT_STREQ(dec.muscle_name(4), "jaw_rotation");
  EXPECT_STREQ(dec.expression_name(8), "jaw_open");
}

TEST(MyofaceEncoder, NamesOnlyOnFirstAndEveryNthFrame) {
  TestRig rig;
  MyofaceEncoder enc;
  EncoderOptions opt;
  opt.names_every_n_frames = 3;
  ASSERT_TRUE(enc.Init(rig.names(), opt).ok());
  auto batch = std::make_unique<DatagramBatch>();
  const int expected[7] = {3, 1, 1, 3, 1, 1, 3};  // names (2) + main on frames 0, 3, 6
  for (int n = 0; n < 7; ++n) {
    FaceState s = MakeState(rig, n);
    ASSERT_TRUE(enc.Encode({&s, nullptr, nullptr, 0}, batch.get()).ok());
    EXPECT_EQ(batch->count, expected[n]) << "frame " << n;
  }
}

TEST(MyofaceEncoder, WorstCaseSizesSplitUnderTheMtu) {
  // 64 muscles with 47-byte names, 16 expressions, 32 AUs, 128 landmarks.
  static char names[kMaxMuscles][kMaxNameBytes];
  static const char* ptrs[kMaxMuscles];
  for (int i = 0; i < kMaxMuscles; ++i) {
    std::memset(names[i], 'a' + (i % 26), kMaxNameBytes - 1);  // 47 letters, unique by prefix
    names[i][0] = 'm';
    names[i][1] = static_cast<char>('0' + i / 10);
    names[i][2] = static_cast<char>('0' + i % 10);
    names[i][kMaxNameBytes - 1] = '\0';
    ptrs[i] = names[i];
  }
  StreamNames sn;
  sn.num_muscles = kMaxMuscles;
  sn.muscle_names = ptrs;
  sn.num_expressions = kMaxExpressions;
  sn.expression_names = ptrs;
  MyofaceEncoder enc;
  EncoderOptions opt;
  opt.send_landmarks = true;
  ASSERT_TRUE(enc.Init(sn, opt).ok());
  FaceState s;
  s.valid = true;
  s.num_muscles = kMaxMuscles;
  s.num_expressions = kMaxExpressions;
  s.top_expression = 3;
  s.num_action_units = kMaxActionUnits;
  Landmarks lm;
  lm.count = kMaxLandmarks;
  lm.success = true;
  auto batch = std::make_unique<DatagramBatch>();
  ASSERT_TRUE(enc.Encode({&s, &lm, nullptr, 0}, batch.get()).ok());
  MyofaceDecoder dec;
  auto d = std::make_unique<MyofaceDatagram>();
  int landmark_points = 0, states = 0;
  for (int i = 0; i < batch->count; ++i) {
    EXPECT_LE(batch->size[i], kSafeDatagramBytes) << "datagram " << i;
    ASSERT_TRUE(dec.Decode(batch->data[i], batch->size[i], d.get()).ok());
    landmark_points += d->has_landmarks ? d->landmark_n : 0;
    states += d->has_state ? 1 : 0;
    if (d->has_state) {
      EXPECT_EQ(batch->size[i], 1392u) << "the documented worst-case main bundle";
      EXPECT_TRUE(d->has_arkit);
      EXPECT_TRUE(d->has_eyes);
    }
  }
  EXPECT_EQ(states, 1);
  EXPECT_EQ(landmark_points, kMaxLandmarks);
  // 64 names of 48 bytes (3 KiB) need at least 3 datagrams; 16 expression names 1.
  EXPECT_GE(batch->count, 3 + 1 + 1 + 2);
  EXPECT_TRUE(dec.names_complete());
  EXPECT_EQ(dec.num_muscle_names(), 64);
  EXPECT_STREQ(dec.muscle_name(63), names[63]);
}

TEST(Encoders, RejectFramesThatDoNotMatchTheNames) {
  TestRig rig;
  for (Protocol p : {Protocol::kMyoface, Protocol::kVmc, Protocol::kOpenSeeFace}) {
    auto enc = CreateEncoder(p);
    ASSERT_TRUE(enc->Init(rig.names(), EncoderOptions{}).ok());
    auto batch = std::make_unique<DatagramBatch>();
    FaceState s = MakeState(rig, 0);
    s.num_muscles = 4;
    Status st = enc->Encode({&s, nullptr, nullptr, 0}, batch.get());
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << ProtocolName(p);
    EXPECT_NE(std::string(st.message()).find("4 muscles"), std::string::npos) << st.message();
    EXPECT_FALSE(enc->Encode({nullptr, nullptr, nullptr, 0}, batch.get()).ok());
  }
}

TEST(Encoders, InitRejectsBadNames) {
  TestRig rig;
  StreamNames n = rig.names();
  const char* bad[5] = {"a", "b,c", "d", "e", "f"};
  n.muscle_names = bad;
  MyofaceEncoder enc;
  Status st = enc.Init(n, EncoderOptions{});
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("muscle name 1"), std::string::npos) << st.message();
  n = rig.names();
  n.num_muscles = kMaxMuscles + 1;
  EXPECT_FALSE(enc.Init(n, EncoderOptions{}).ok());
}

FaceState PoisonedState(const TestRig& rig) {
  FaceState s = MakeState(rig, 2);
  s.time_s = NAN;
  s.pose.yaw_deg = NAN;
  s.pose.scale = INFINITY;
  s.pose.quat_wxyz[2] = -INFINITY;
  s.contraction[2] = NAN;
  s.expression_weight[1] = NAN;
  s.au_intensity[0] = INFINITY;
  s.jaw_open = NAN;
  s.eye_closure_left = NAN;
  s.residual_px = NAN;
  return s;
}

TEST(Encoders, NonFiniteInputNeverReachesTheWire) {
  TestRig rig;
  FaceState s = PoisonedState(rig);
  Landmarks lm = MakeLandmarks(2, true);
  lm.x_px[7] = INFINITY;  // a present point with a broken coordinate
  float pts[68 * 3];
  for (int i = 0; i < 68 * 3; ++i) pts[i] = static_cast<float>(i % 13) - 6.0f;
  pts[30] = NAN;
  StreamFrame f{&s, &lm, pts, 0};
  auto batch = std::make_unique<DatagramBatch>();
  EncoderOptions opt;
  opt.send_landmarks = true;

  MyofaceEncoder me;
  ASSERT_TRUE(me.Init(rig.names(), opt).ok());
  ASSERT_TRUE(me.Encode(f, batch.get()).ok());
  EXPECT_GE(batch->nonfinite_replaced, 10);
  MyofaceDecoder dec;  // rejects any non-finite float, so "ok" is a second proof
  auto d = std::make_unique<MyofaceDatagram>();
  for (int i = 0; i < batch->count; ++i) {
    EXPECT_FALSE(HasNonFiniteWord(batch->data[i], batch->size[i])) << "myoface datagram " << i;
    Status st = dec.Decode(batch->data[i], batch->size[i], d.get());
    EXPECT_TRUE(st.ok()) << st.message();
    if (d->has_state) {
      EXPECT_TRUE(d->flags & schema::kFlagSanitised);
      EXPECT_EQ(d->pose[0], 0.0f);
      EXPECT_EQ(d->muscles[2], 0.0f);
      EXPECT_EQ(d->time_s, 0.0);
    }
  }

  VmcEncoder ve;
  ASSERT_TRUE(ve.Init(rig.names(), opt).ok());
  ASSERT_TRUE(ve.Encode(f, batch.get()).ok());
  EXPECT_GT(batch->nonfinite_replaced, 0);
  ASSERT_EQ(batch->count, 1);
  EXPECT_EQ(batch->size[0], 808u) << "documented VMC bundle size";
  EXPECT_FALSE(HasNonFiniteWord(batch->data[0], batch->size[0]));
  auto v = std::make_unique<VmcDatagram>();
  EXPECT_TRUE(DecodeVmc(batch->data[0], batch->size[0], v.get()).ok());

  OpenSeeFaceEncoder oe;
  ASSERT_TRUE(oe.Init(rig.names(), opt).ok());
  ASSERT_TRUE(oe.Encode(f, batch.get()).ok());
  EXPECT_GT(batch->nonfinite_replaced, 0);
  ASSERT_EQ(batch->size[0], 1785u);
  // Every 4-byte field after the f64 time and u8 success (offset 29) is a float.
  for (size_t off = 8; off + 4 <= 1785; off += (off == 28 ? 1 : 4)) {
    if (off == 28) continue;
    float x;
    std::memcpy(&x, batch->data[0] + off, 4);
    ASSERT_TRUE(std::isfinite(x)) << "openseeface offset " << off;
  }
  double t;
  std::memcpy(&t, batch->data[0], 8);
  EXPECT_TRUE(std::isfinite(t));
}

TEST(Encoders, AllocateNothingPerFrame) {
  TestRig rig;
  EncoderOptions opt;
  opt.send_landmarks = true;
  opt.names_every_n_frames = 10;
  auto batch = std::make_unique<DatagramBatch>();
  float pts[68 * 3] = {};
  for (Protocol p : {Protocol::kMyoface, Protocol::kVmc, Protocol::kOpenSeeFace}) {
    auto enc = CreateEncoder(p);
    ASSERT_TRUE(enc->Init(rig.names(), opt).ok());
    FaceState states[2] = {MakeState(rig, 1), PoisonedState(rig)};
    Landmarks lm = MakeLandmarks(1, true);
    int failures = 0;
    uint64_t allocations;
    {
      myoface::test::AllocCounter counter;
      for (int n = 0; n < 50; ++n) {
        failures += enc->Encode({&states[n % 2], &lm, pts, 1.7e9 + n}, batch.get()).ok() ? 0 : 1;
      }
      allocations = counter.count();
    }
    EXPECT_EQ(failures, 0) << ProtocolName(p);
    EXPECT_EQ(allocations, 0u) << ProtocolName(p);
  }
}

TEST(Protocol, NamesAndDefaultPorts) {
  Protocol p;
  ASSERT_TRUE(ParseProtocol("vmc", &p));
  EXPECT_EQ(p, Protocol::kVmc);
  ASSERT_TRUE(ParseProtocol("openseeface", &p));
  EXPECT_EQ(DefaultPort(p), 11573);
  EXPECT_EQ(DefaultPort(Protocol::kVmc), 39539);
  EXPECT_FALSE(ParseProtocol("osc", &p));
  EXPECT_FALSE(ParseProtocol(nullptr, &p));
}

}  // namespace
}  // namespace myoface::sinks
