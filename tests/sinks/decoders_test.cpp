// Decoders treat input as hostile: malformed datagrams are rejected with a reason, never
// crash (truncations of valid packets, hand-made bad messages, seeded random mutations).
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/platform/sinks/myoface_decoder.h"
#include "myoface/platform/sinks/myoface_encoder.h"
#include "myoface/platform/sinks/openseeface_encoder.h"
#include "myoface/platform/sinks/vmc_decoder.h"
#include "myoface/platform/sinks/vmc_encoder.h"
#include "osc_writer.h"
#include "sink_test_util.h"

namespace myoface::sinks {
namespace {

using Bytes = std::vector<uint8_t>;

/// Stream syntax over OscWriter for hand-made datagrams (this file used to build them
/// with oscpack, whose arm64 build aborts). The writer's bytes are checked on their own
/// in osc_codec_test.cpp, against oscpack where it works.
namespace osc {
struct BeginMessage {
  explicit BeginMessage(const char* a) : address(a) {}
  const char* address;
};
constexpr struct EndMessageTag {
} EndMessage{};
constexpr struct BeginBundleImmediateTag {
} BeginBundleImmediate{};
constexpr struct EndBundleTag {
} EndBundle{};

class OutboundPacketStream {
 public:
  explicit OutboundPacketStream(OscWriter* w) : w_(w) {}
  OutboundPacketStream& operator<<(const BeginMessage& m) {
    return w_->BeginMessage(m.address), *this;
  }
  OutboundPacketStream& operator<<(EndMessageTag) { return w_->EndMessage(), *this; }
  OutboundPacketStream& operator<<(BeginBundleImmediateTag) { return w_->BeginBundle(1), *this; }
  OutboundPacketStream& operator<<(EndBundleTag) { return w_->EndBundle(), *this; }
  OutboundPacketStream& operator<<(int v) { return w_->Int32(v), *this; }
  OutboundPacketStream& operator<<(float v) { return w_->Float(v), *this; }
  OutboundPacketStream& operator<<(double v) { return w_->Double(v), *this; }
  OutboundPacketStream& operator<<(const char* v) { return w_->String(v), *this; }

 private:
  OscWriter* w_;
};
}  // namespace osc

/// Builds an OSC datagram (the test's own construction, not our encoder).
class Builder {
 public:
  Builder() : w_(buf_, sizeof buf_), p_(&w_) {}
  osc::OutboundPacketStream& p() { return p_; }
  Bytes bytes() const {
    EXPECT_TRUE(w_.complete()) << (w_.error() != nullptr ? w_.error() : "unfinished packet");
    return Bytes(buf_, buf_ + w_.size());
  }

 private:
  uint8_t buf_[4096];
  OscWriter w_;
  osc::OutboundPacketStream p_;
};

void FrameMsg(osc::OutboundPacketStream& p) {
  p << osc::BeginMessage("/myoface/frame") << 1 << 2 << 0.5 << 1 << 0 << 0 << osc::EndMessage;
}

std::string Reject(const Bytes& b) {
  MyofaceDecoder dec;
  auto d = std::make_unique<MyofaceDatagram>();
  Status st = dec.Decode(b.data(), b.size(), d.get());
  return st.ok() ? "" : st.message();
}

TEST(MyofaceDecoder, RejectsHandMadeMalformedDatagrams) {
  {  // bare message
    Builder b;
    FrameMsg(b.p());
    EXPECT_NE(Reject(b.bytes()).find("bare message"), std::string::npos);
  }
  {  // first message is not /myoface/frame
    Builder b;
    b.p() << osc::BeginBundleImmediate << osc::BeginMessage("/myoface/pose") << 1.0f
          << osc::EndMessage << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("expected /myoface/frame"), std::string::npos);
  }
  {  // wrong type tags on /myoface/frame
    Builder b;
    b.p() << osc::BeginBundleImmediate << osc::BeginMessage("/myoface/frame") << 1 << 2 << 0.5f
          << osc::EndMessage << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("are not ,iidiii"), std::string::npos);
  }
  {  // NaN among the muscles
    Builder b;
    b.p() << osc::BeginBundleImmediate;
    FrameMsg(b.p());
    b.p() << osc::BeginMessage("/myoface/muscles") << 0.5f << NAN << osc::EndMessage
          << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("argument 1 is not finite"), std::string::npos)
        << Reject(b.bytes());
  }
  {  // 65 muscles (over kMaxMuscles)
    Builder b;
    b.p() << osc::BeginBundleImmediate;
    FrameMsg(b.p());
    b.p() << osc::BeginMessage("/myoface/muscles");
    for (int i = 0; i < 65; ++i) b.p() << 0.0f;
    b.p() << osc::EndMessage << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("at most 64"), std::string::npos);
  }
  {  // names chunk beyond the announced total
    Builder b;
    b.p() << osc::BeginBundleImmediate;
    FrameMsg(b.p());
    b.p() << osc::BeginMessage("/myoface/muscle_names") << 3 << 4 << "a"
          << "b" << osc::EndMessage << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("outside"), std::string::npos) << Reject(b.bytes());
  }
  {  // landmark total above kMaxLandmarks
    Builder b;
    b.p() << osc::BeginBundleImmediate;
    FrameMsg(b.p());
    b.p() << osc::BeginMessage("/myoface/landmarks") << 0 << 1000 << 1.0f << 2.0f << 1.0f
          << osc::EndMessage << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("outside"), std::string::npos);
  }
  {  // partial state: pose without the rest
    Builder b;
    b.p() << osc::BeginBundleImmediate;
    FrameMsg(b.p());
    b.p() << osc::BeginMessage("/myoface/pose");
    for (int i = 0; i < 11; ++i) b.p() << 0.0f;
    b.p() << osc::EndMessage << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("1 of the 5"), std::string::npos) << Reject(b.bytes());
  }
  {  // nested bundle
    Builder b;
    b.p() << osc::BeginBundleImmediate << osc::BeginBundleImmediate << osc::EndBundle
          << osc::EndBundle;
    EXPECT_NE(Reject(b.bytes()).find("nested"), std::string::npos);
  }
  EXPECT_NE(Reject({}).find("empty"), std::string::npos);
  EXPECT_NE(Reject({'#', 'b', 'u'}).find("multiple of 4"), std::string::npos);
  EXPECT_FALSE(Reject({'#', 'b', 'u', 'n', 'd', 'l', 'e', 0}).empty())
      << "bundle without its timetag";
}

/// "#bundle\0", an immediate timetag, then one element of the given raw size word and
/// `payload` bytes of zeros.
Bytes BundleWithElementSize(uint32_t size_word, size_t payload) {
  Bytes b = {'#', 'b', 'u', 'n', 'd', 'l', 'e', 0, 0, 0, 0, 0, 0, 0, 0, 1};
  for (int i = 3; i >= 0; --i) b.push_back(static_cast<uint8_t>(size_word >> (8 * i)));
  b.resize(b.size() + payload, 0);
  return b;
}

TEST(Decoders, CraftedBundleFramingIsRejected) {
  // Regressions: a zero-length element (oscpack left its address null), a negative
  // element size (oscpack 1.1.0 looped forever on it), an unaligned and an over-long one.
  auto vd = std::make_unique<VmcDatagram>();
  for (const Bytes& b : {BundleWithElementSize(0, 0), BundleWithElementSize(0xfffffffcu, 8),
                         BundleWithElementSize(6, 8), BundleWithElementSize(64, 8)}) {
    EXPECT_FALSE(Reject(b).empty())
        << "myoface accepted a crafted bundle of " << b.size() << " bytes";
    EXPECT_FALSE(DecodeVmc(b.data(), b.size(), vd.get()).ok());
  }
}

TEST(VmcDecoder, RejectsWrongTypeTagsAndGarbage) {
  auto d = std::make_unique<VmcDatagram>();
  {
    Builder b;
    b.p() << osc::BeginMessage("/VMC/Ext/Blend/Val") << "Joy" << 1 << osc::EndMessage;
    Bytes x = b.bytes();
    Status st = DecodeVmc(x.data(), x.size(), d.get());
    EXPECT_NE(std::string(st.message()).find("are not ,sf"), std::string::npos) << st.message();
  }
  {
    Builder b;
    b.p() << osc::BeginMessage("/VMC/Ext/Bone/Pos") << "Head" << 0.f << 0.f << 0.f << 0.f << 0.f
          << 0.f << INFINITY << osc::EndMessage;
    Bytes x = b.bytes();
    EXPECT_FALSE(DecodeVmc(x.data(), x.size(), d.get()).ok());
  }
  {  // a plain message (no bundle) is valid VMC
    Builder b;
    b.p() << osc::BeginMessage("/VMC/Ext/Blend/Val") << "Joy" << 0.5f << osc::EndMessage;
    Bytes x = b.bytes();
    ASSERT_TRUE(DecodeVmc(x.data(), x.size(), d.get()).ok());
    EXPECT_FLOAT_EQ(d->Blend("Joy"), 0.5f);
  }
  {  // bundles nested 6 deep
    Builder b;
    for (int i = 0; i < 6; ++i) b.p() << osc::BeginBundleImmediate;
    for (int i = 0; i < 6; ++i) b.p() << osc::EndBundle;
    Bytes x = b.bytes();
    EXPECT_NE(std::string(DecodeVmc(x.data(), x.size(), d.get()).message()).find("nested"),
              std::string::npos);
  }
  // An address without a type tag string is an old-style OSC message with no
  // arguments: accepted, but it carries nothing.
  const uint8_t bare[8] = {'/', 'V', 'M', 'C', 0, 0, 0, 0};
  if (DecodeVmc(bare, sizeof bare, d.get()).ok()) {
    EXPECT_EQ(d->num_blend, 0);
    EXPECT_FALSE(d->has_head);
  }
  const uint8_t junk[8] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', 0};  // bundle without its timetag
  EXPECT_FALSE(DecodeVmc(junk, sizeof junk, d.get()).ok());
}

TEST(MyofaceDecoder, EyesRoundTripAndAnInvalidGazeGoesOutAsZero) {
  test::TestRig rig;
  auto batch = std::make_unique<DatagramBatch>();
  FaceState s = test::MakeState(rig, 1);
  s.eye_left.openness = 0.8f;
  s.eye_left.pupil_found = true;
  s.eye_left.pupil_x_px = 310.5f;
  s.eye_left.pupil_y_px = 200.25f;
  s.eye_left.gaze_valid = true;
  s.eye_left.gaze_yaw_deg = 12.5f;
  s.eye_left.gaze_pitch_deg = -4.0f;
  s.eye_right.openness = 0.1f;
  s.eye_right.gaze_valid = false;
  s.eye_right.gaze_yaw_deg = NAN;  // not valid: sent as 0, so not a sanitised value
  MyofaceEncoder me;
  ASSERT_TRUE(me.Init(rig.names(), EncoderOptions()).ok());
  ASSERT_TRUE(me.Encode({&s, nullptr, nullptr, 0}, batch.get()).ok());
  MyofaceDecoder dec;
  auto md = std::make_unique<MyofaceDatagram>();
  int states = 0;
  for (int i = 0; i < batch->count; ++i) {
    ASSERT_TRUE(dec.Decode(batch->data[i], batch->size[i], md.get()).ok());
    if (!md->has_state) continue;
    ++states;
    ASSERT_TRUE(md->has_eyes);
    EXPECT_EQ(md->flags & schema::kFlagSanitised, 0);
    const EyeState& l = md->eyes[0];
    EXPECT_FLOAT_EQ(l.openness, 0.8f);
    EXPECT_FALSE(l.pupil_found) << "pupil pixels are not streamed";
    EXPECT_TRUE(l.gaze_valid);
    EXPECT_FLOAT_EQ(l.gaze_yaw_deg, 12.5f);
    EXPECT_FLOAT_EQ(l.gaze_pitch_deg, -4.0f);
    const EyeState& r = md->eyes[1];
    EXPECT_FLOAT_EQ(r.openness, 0.1f);
    EXPECT_FALSE(r.gaze_valid);
    EXPECT_EQ(r.gaze_yaw_deg, 0.0f);
  }
  EXPECT_EQ(states, 1);
}

/// Valid datagrams of the three protocols, for truncation and mutation.
struct Corpus {
  std::vector<Bytes> myoface, vmc, osf;
};

Corpus MakeCorpus() {
  test::TestRig rig;
  Corpus c;
  auto batch = std::make_unique<DatagramBatch>();
  EncoderOptions opt;
  opt.send_landmarks = true;
  FaceState s = test::MakeState(rig, 3);
  Landmarks lm = test::MakeLandmarks(3);
  MyofaceEncoder me;
  VmcEncoder ve;
  OpenSeeFaceEncoder oe;
  EXPECT_TRUE(me.Init(rig.names(), opt).ok());
  EXPECT_TRUE(ve.Init(rig.names(), opt).ok());
  EXPECT_TRUE(oe.Init(rig.names(), opt).ok());
  EXPECT_TRUE(me.Encode({&s, &lm, nullptr, 1.7e9}, batch.get()).ok());
  for (int i = 0; i < batch->count; ++i)
    c.myoface.emplace_back(batch->data[i], batch->data[i] + batch->size[i]);
  EXPECT_TRUE(ve.Encode({&s, &lm, nullptr, 1.7e9}, batch.get()).ok());
  c.vmc.emplace_back(batch->data[0], batch->data[0] + batch->size[0]);
  EXPECT_TRUE(oe.Encode({&s, &lm, nullptr, 0}, batch.get()).ok());
  c.osf.emplace_back(batch->data[0], batch->data[0] + batch->size[0]);
  return c;
}

// A cut at a bundle-element boundary is a valid, shorter bundle (OSC allows it); any
// other cut must be rejected, and a main bundle that lost part of its state too.
TEST(Decoders, EveryTruncationIsRejectedOrAShorterValidBundle) {
  Corpus c = MakeCorpus();
  MyofaceDecoder dec;
  auto md = std::make_unique<MyofaceDatagram>();
  auto vd = std::make_unique<VmcDatagram>();
  auto faces = std::make_unique<OpenSeeFaceFace[]>(kOpenSeeFaceMaxFaces);
  int n;
  for (const Bytes& b : c.myoface) {
    ASSERT_TRUE(dec.Decode(b.data(), b.size(), md.get()).ok());
    for (size_t len = 0; len < b.size(); ++len) {
      if (dec.Decode(b.data(), len, md.get()).ok()) {
        EXPECT_FALSE(md->has_state || md->has_landmarks)
            << "myoface cut at " << len << " of " << b.size();
        EXPECT_EQ(len, 72u) << "only the /myoface/frame prefix (16 + 4 + 52 bytes) is a valid cut";
      }
    }
  }
  for (const Bytes& b : c.vmc) {
    ASSERT_TRUE(DecodeVmc(b.data(), b.size(), vd.get()).ok());
    int accepted = 0;
    for (size_t len = 0; len < b.size(); ++len) {
      if (DecodeVmc(b.data(), len, vd.get()).ok()) {
        ++accepted;
        EXPECT_FALSE(vd->applied) << "vmc cut at " << len << ": Apply is the last message";
      }
    }
    EXPECT_LE(accepted, 20) << "at most one valid cut per element boundary";
  }
  for (size_t len = 0; len < c.osf[0].size(); ++len) {
    EXPECT_FALSE(
        DecodeOpenSeeFace(c.osf[0].data(), len, faces.get(), kOpenSeeFaceMaxFaces, &n).ok());
  }
}

uint32_t Seed() {
  const char* env = std::getenv("MYOFACE_TEST_SEED");
  uint32_t seed =
      env != nullptr ? static_cast<uint32_t>(std::strtoul(env, nullptr, 10)) : 20261213u;
  std::printf("MYOFACE_TEST_SEED=%u\n", seed);
  return seed;
}

TEST(Decoders, RandomMutationsNeverCrashAndAcceptedOutputIsFinite) {
  Corpus c = MakeCorpus();
  std::mt19937 rng(Seed());
  MyofaceDecoder dec;
  auto md = std::make_unique<MyofaceDatagram>();
  auto vd = std::make_unique<VmcDatagram>();
  auto faces = std::make_unique<OpenSeeFaceFace[]>(kOpenSeeFaceMaxFaces);
  int accepted = 0, rejected = 0;
  auto mutate = [&rng](Bytes b) {
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits && !b.empty(); ++e) {
      size_t at = rng() % b.size();
      switch (rng() % 4) {
        case 0:
          b[at] = static_cast<uint8_t>(rng());
          break;  // random byte
        case 1:
          b[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
          break;  // bit flip
        case 2:
          b[at] = (rng() % 2) ? 0xff : 0x7f;
          break;  // size/exponent bytes
        case 3:
          b.resize(b.size() - std::min<size_t>(b.size(), 4 * (rng() % 3)));
          break;
      }
    }
    return b;
  };
  for (int i = 0; i < 3000; ++i) {
    Bytes m = mutate(c.myoface[rng() % c.myoface.size()]);
    if (dec.Decode(m.data(), m.size(), md.get()).ok()) {
      ++accepted;
      for (int k = 0; k < md->num_muscles; ++k) ASSERT_TRUE(std::isfinite(md->muscles[k]));
      ASSERT_LE(md->num_muscles, kMaxMuscles);
    } else {
      ++rejected;
    }
    Bytes v = mutate(c.vmc[0]);
    if (DecodeVmc(v.data(), v.size(), vd.get()).ok()) {
      for (int k = 0; k < vd->num_blend; ++k) ASSERT_TRUE(std::isfinite(vd->blend_value[k]));
    }
    Bytes o = mutate(c.osf[0]);
    int n = 0;
    if (DecodeOpenSeeFace(o.data(), o.size(), faces.get(), kOpenSeeFaceMaxFaces, &n).ok()) {
      ASSERT_EQ(n, 1);
      for (float f : faces[0].features) ASSERT_TRUE(std::isfinite(f));
    }
  }
  EXPECT_GT(rejected, 100);  // the mutations do hit the checks
  (void)accepted;
}

}  // namespace
}  // namespace myoface::sinks
