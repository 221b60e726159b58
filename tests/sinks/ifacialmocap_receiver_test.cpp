// Our iFacialMocap datagrams read by a decoder written from VMagicMirror's iFacialMocap
// receiver (ifacialmocap_reader.h), for the six cases of receiver_scene.h.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "ifacialmocap_reader.h"
#include "myoface/platform/sinks/ifacialmocap_encoder.h"
#include "receiver_scene.h"

namespace myoface::sinks {
namespace {

using test::Case;
using test::IFacialMocapReading;
using test::ReceiverScene;
namespace unity = test::unity;

class IFacialMocapReceiver : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(scene_.Load());
    ASSERT_TRUE(enc_.Init(scene_.names(), EncoderOptions{}).ok());
  }
  IFacialMocapReading Read(Case c) {
    StreamFrame f = scene_.Pose(c);
    EXPECT_TRUE(enc_.Encode(f, batch_.get()).ok());
    EXPECT_EQ(batch_->count, 1);
    EXPECT_LE(batch_->size[0], kSafeDatagramBytes);
    text_.assign(reinterpret_cast<const char*>(batch_->data[0]), batch_->size[0]);
    return test::ReadIFacialMocap(text_);
  }
  ReceiverScene scene_;
  IFacialMocapEncoder enc_;
  std::unique_ptr<DatagramBatch> batch_ = std::make_unique<DatagramBatch>();
  std::string text_;
};

TEST_F(IFacialMocapReceiver, FrontalFaceIsAcceptedWithEveryNameTheReceiverReads) {
  IFacialMocapReading r = Read(Case::kFrontal);
  ASSERT_TRUE(r.accepted) << text_;
  ASSERT_TRUE(r.has_head) << text_;
  EXPECT_LT(unity::Angle(r.head, unity::Quaternion{}), 0.5f);
  for (char c : text_)
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "ASCII text, as Encoding.ASCII reads it";
  EXPECT_EQ(text_.back(), '|') << "the last rotation ends with '|' too";
  EXPECT_EQ(std::count(text_.begin(), text_.end(), '='), 1);
  int n = 0;
  const char* const* names = test::VmmNames(&n);
  ASSERT_EQ(n, 52);
  for (int i = 0; i < n; ++i) {
    const std::string name = names[i];
    const std::string sent =
        name == "browDown_Right" ? "browDown_R" : name;  // its typo, iFacialMocap's name
    ASSERT_EQ(r.blend.count(sent), 1u) << sent;
    EXPECT_NEAR(r.blend[sent], 0.0f, 1e-6f) << sent;
  }
  EXPECT_EQ(r.blend.size(), 52u) << "nothing else";
}

TEST_F(IFacialMocapReceiver, YawAndPitchTurnTheHeadAsTheVmcHead) {
  IFacialMocapReading y = Read(Case::kYaw20);
  unity::Vector3 fwd = unity::Rotate(y.head, {0, 0, 1});
  EXPECT_NEAR(fwd.x, -std::sin(20 * M_PI / 180), 0.01) << "the avatar turns to its left";
  EXPECT_NEAR(fwd.y, 0.0f, 0.01f);
  IFacialMocapReading p = Read(Case::kPitch20);
  fwd = unity::Rotate(p.head, {0, 0, 1});
  EXPECT_NEAR(fwd.y, -std::sin(20 * M_PI / 180), 0.01) << "looks down";
  EXPECT_NEAR(fwd.x, 0.0f, 0.01f);
}

TEST_F(IFacialMocapReceiver, LeftBlinkJawAndGaze) {
  IFacialMocapReading b = Read(Case::kBlinkLeft);
  EXPECT_NEAR(b.blend["eyeBlink_L"], 1.0f, 1e-6f);
  EXPECT_NEAR(b.blend["eyeBlink_R"], 0.0f, 1e-6f);
  IFacialMocapReading j = Read(Case::kJawOpen);
  EXPECT_NEAR(j.blend["jawOpen"], 1.0f, 1e-6f);
  EXPECT_NEAR(j.blend["mouthClose"], 0.0f, 1e-6f);
  IFacialMocapReading g = Read(Case::kGazeLeft);
  EXPECT_NEAR(g.blend["eyeLookOut_L"], 0.67f, 1e-6f) << "20 of 30 degrees, in hundredths";
  EXPECT_NEAR(g.blend["eyeLookIn_R"], 0.67f, 1e-6f);
  EXPECT_NEAR(g.blend["eyeLookIn_L"], 0.0f, 1e-6f);
}

TEST_F(IFacialMocapReceiver, NoFaceSendsNothing) {
  StreamFrame f = scene_.Pose(Case::kFrontal);
  scene_.state().valid = false;
  ASSERT_TRUE(enc_.Encode(f, batch_.get()).ok());
  EXPECT_EQ(batch_->count, 0);
}

}  // namespace
}  // namespace myoface::sinks
