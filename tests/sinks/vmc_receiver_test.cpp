// Our VMC stream applied by a decoder written from EVMC4U's ExternalReceiver.cs
// (evmc4u_reader.h) to a VRM 0.x, a VRM 1.0 and a Perfect Sync (ARKit-named) avatar, for
// the six cases of receiver_scene.h.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>
#include <oscpack/osc/OscTypes.h>

#include "evmc4u_reader.h"
#include "myoface/platform/sinks/vmc_encoder.h"
#include "receiver_scene.h"

namespace myoface::sinks {
namespace {

using test::Case;
using test::Evmc4uAvatar;
using test::Evmc4uReceiver;
using test::ReceiverScene;
namespace unity = test::unity;

bool OscpackUsable() { return sizeof(osc::int32) == 4; }

Evmc4uAvatar AvatarFor(VmcNames names) {
  Evmc4uAvatar a;
  if (names == VmcNames::kVrm1) {
    a.vrm1 = true;
    a.clips = test::Vrm1Presets();
  } else {
    a.clips = test::Vrm0Presets();
    if (names == VmcNames::kArkit) {
      // A Perfect Sync avatar: its 52 custom clips carry ARKit's names (as typed by
      // hand here from Apple's list, not from our table).
      for (const char* n : {"eyeBlinkLeft",      "eyeLookDownLeft",    "eyeLookInLeft",
                            "eyeLookOutLeft",    "eyeLookUpLeft",      "eyeSquintLeft",
                            "eyeWideLeft",       "eyeBlinkRight",      "eyeLookDownRight",
                            "eyeLookInRight",    "eyeLookOutRight",    "eyeLookUpRight",
                            "eyeSquintRight",    "eyeWideRight",       "jawForward",
                            "jawLeft",           "jawRight",           "jawOpen",
                            "mouthClose",        "mouthFunnel",        "mouthPucker",
                            "mouthLeft",         "mouthRight",         "mouthSmileLeft",
                            "mouthSmileRight",   "mouthFrownLeft",     "mouthFrownRight",
                            "mouthDimpleLeft",   "mouthDimpleRight",   "mouthStretchLeft",
                            "mouthStretchRight", "mouthRollLower",     "mouthRollUpper",
                            "mouthShrugLower",   "mouthShrugUpper",    "mouthPressLeft",
                            "mouthPressRight",   "mouthLowerDownLeft", "mouthLowerDownRight",
                            "mouthUpperUpLeft",  "mouthUpperUpRight",  "browDownLeft",
                            "browDownRight",     "browInnerUp",        "browOuterUpLeft",
                            "browOuterUpRight",  "cheekPuff",          "cheekSquintLeft",
                            "cheekSquintRight",  "noseSneerLeft",      "noseSneerRight",
                            "tongueOut"}) {
        a.clips.push_back(n);
      }
    }
  }
  return a;
}

class VmcReceiver : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!OscpackUsable())
      GTEST_SKIP() << "this oscpack build has an 8-byte osc::int32 (Debian arm64)";
    ASSERT_TRUE(scene_.Load());
  }
  // One frame of case c sent with name set `names` to an avatar of that kind.
  std::unique_ptr<Evmc4uReceiver> Show(Case c, VmcNames names, EncoderOptions opt = {}) {
    opt.vmc_names = names;
    VmcEncoder enc;
    EXPECT_TRUE(enc.Init(scene_.names(), opt).ok());
    StreamFrame f = scene_.Pose(c);
    EXPECT_TRUE(enc.Encode(f, batch_.get()).ok());
    auto rx = std::make_unique<Evmc4uReceiver>(AvatarFor(names));
    for (int i = 0; i < batch_->count; ++i) {
      EXPECT_LE(batch_->size[i], kSafeDatagramBytes);
      rx->Receive(batch_->data[i], batch_->size[i]);
    }
    EXPECT_EQ(rx->applies, 1) << "one Apply per frame, after every value";
    EXPECT_TRUE(rx->unmatched.empty())
        << "a name the avatar does not have: " << *rx->unmatched.begin();
    return rx;
  }
  ReceiverScene scene_;
  std::unique_ptr<DatagramBatch> batch_ = std::make_unique<DatagramBatch>();
};

const VmcNames kAllSets[] = {VmcNames::kVrm0, VmcNames::kVrm1, VmcNames::kArkit};

TEST_F(VmcReceiver, FrontalHeadSitsOnTheNeckAndNothingMoves) {
  for (VmcNames n : kAllSets) {
    auto rx = Show(Case::kFrontal, n);
    ASSERT_EQ(rx->bone_rotation.count("Head"), 1u);
    EXPECT_LT(unity::Angle(rx->bone_rotation["Head"], unity::Quaternion{}), 0.5f);
    // BonePositionSynchronize applies the position: it must be a neck-to-head offset.
    const unity::Vector3 p = rx->bone_position["Head"];
    EXPECT_NEAR(p.x, 0.0f, 1e-6f);
    EXPECT_NEAR(p.y, 0.1f, 1e-6f);
    EXPECT_NEAR(p.z, 0.0f, 1e-6f);
    EXPECT_EQ(rx->bone_rotation.count("LeftEye"), 0u) << "no gaze, no eye bones";
    EXPECT_EQ(rx->available, 1);
    for (const auto& kv : rx->applied) EXPECT_NEAR(kv.second, 0.0f, 1e-6f) << kv.first;
  }
}

TEST_F(VmcReceiver, YawTurnsTheAvatarToItsLeftAndPitchNodsItDown) {
  for (VmcNames n : kAllSets) {
    auto yaw = Show(Case::kYaw20, n);
    const unity::Quaternion q = yaw->bone_rotation["Head"];
    EXPECT_NEAR(unity::Angle(q, unity::Quaternion{}), 20.0f, 0.5f);
    // The avatar faces +z; its left is -x. The subject turned to their left.
    unity::Vector3 fwd = unity::Rotate(q, {0, 0, 1});
    EXPECT_NEAR(fwd.x, -std::sin(20 * M_PI / 180), 0.01);
    EXPECT_NEAR(fwd.y, 0.0f, 0.01f);
    auto pitch = Show(Case::kPitch20, n);
    fwd = unity::Rotate(pitch->bone_rotation["Head"], {0, 0, 1});
    EXPECT_NEAR(fwd.y, -std::sin(20 * M_PI / 180), 0.01) << "looks down";
    EXPECT_NEAR(fwd.x, 0.0f, 0.01f);
    EXPECT_NEAR(pitch->bone_position["Head"].y, 0.1f, 1e-6f) << "still on the neck";
  }
}

TEST_F(VmcReceiver, LeftEyeBlinkClosesOnlyTheAvatarsLeftEye) {
  auto v0 = Show(Case::kBlinkLeft, VmcNames::kVrm0);
  EXPECT_NEAR(v0->Clip("Blink_L"), 1.0f, 1e-6f);
  EXPECT_NEAR(v0->Clip("Blink_R"), 0.0f, 1e-6f);
  EXPECT_NEAR(v0->Clip("Blink"), 0.0f, 1e-6f);
  auto v1 = Show(Case::kBlinkLeft, VmcNames::kVrm1);
  EXPECT_NEAR(v1->Clip("blinkLeft"), 1.0f, 1e-6f);
  EXPECT_NEAR(v1->Clip("blinkRight"), 0.0f, 1e-6f);
  auto ak = Show(Case::kBlinkLeft, VmcNames::kArkit);
  EXPECT_NEAR(ak->Clip("eyeBlinkLeft"), 1.0f, 1e-6f);
  EXPECT_NEAR(ak->Clip("eyeBlinkRight"), 0.0f, 1e-6f);
}

TEST_F(VmcReceiver, OpenJawOpensTheMouth) {
  EXPECT_NEAR(Show(Case::kJawOpen, VmcNames::kVrm0)->Clip("A"), 1.0f, 1e-6f);
  EXPECT_NEAR(Show(Case::kJawOpen, VmcNames::kVrm1)->Clip("aa"), 1.0f, 1e-6f);
  auto ak = Show(Case::kJawOpen, VmcNames::kArkit);
  EXPECT_NEAR(ak->Clip("jawOpen"), 1.0f, 1e-6f);
  EXPECT_NEAR(ak->Clip("mouthClose"), 0.0f, 1e-6f) << "not estimated: 0, not faked";
}

TEST_F(VmcReceiver, GazeLeftTurnsTheEyesToTheAvatarsLeft) {
  auto v0 = Show(Case::kGazeLeft, VmcNames::kVrm0);
  EXPECT_NEAR(v0->Clip("LookLeft"), 20.0f / 30.0f, 1e-4f);
  EXPECT_NEAR(v0->Clip("LookRight"), 0.0f, 1e-6f);
  for (const char* eye : {"LeftEye", "RightEye"}) {
    ASSERT_EQ(v0->bone_rotation.count(eye), 1u) << eye;
    const unity::Vector3 fwd = unity::Rotate(v0->bone_rotation[eye], {0, 0, 1});
    EXPECT_NEAR(fwd.x, -std::sin(20 * M_PI / 180), 0.01) << eye;
  }
  EXPECT_LT(v0->bone_position["LeftEye"].x, 0.0f) << "the left eye sits on the avatar's left (-x)";
  EXPECT_LT(unity::Angle(v0->bone_rotation["Head"], unity::Quaternion{}), 0.5f) << "the head stays";
  auto v1 = Show(Case::kGazeLeft, VmcNames::kVrm1);
  EXPECT_NEAR(v1->Clip("lookLeft"), 20.0f / 30.0f, 1e-4f);
  auto ak = Show(Case::kGazeLeft, VmcNames::kArkit);
  EXPECT_GT(ak->Clip("eyeLookOutLeft"), 0.5f) << "the left eye turns outwards";
  EXPECT_GT(ak->Clip("eyeLookInRight"), 0.5f) << "the right eye turns inwards";
  EXPECT_NEAR(ak->Clip("eyeLookInLeft"), 0.0f, 1e-6f);
  EXPECT_NEAR(ak->Clip("eyeLookOutRight"), 0.0f, 1e-6f);
}

TEST_F(VmcReceiver, RootPositionOnlyWhenAskedAndTheHeadNeverLeavesTheNeck) {
  StreamFrame f = scene_.Pose(Case::kFrontal);
  scene_.state().pose.tx_px += 60;  // the face 60 px (20 mm) to the image's right
  EncoderOptions opt;
  VmcEncoder enc;
  ASSERT_TRUE(enc.Init(scene_.names(), opt).ok());
  ASSERT_TRUE(enc.Encode(f, batch_.get()).ok());
  Evmc4uReceiver off(AvatarFor(VmcNames::kVrm0));
  off.Receive(batch_->data[0], batch_->size[0]);
  EXPECT_NEAR(off.root_position.x, 0.0f, 1e-6f);
  EXPECT_NEAR(off.bone_position["Head"].x, 0.0f, 1e-6f);
  opt.vmc_root_position = true;
  ASSERT_TRUE(enc.Init(scene_.names(), opt).ok());
  ASSERT_TRUE(enc.Encode(f, batch_.get()).ok());
  Evmc4uReceiver on(AvatarFor(VmcNames::kVrm0));
  on.Receive(batch_->data[0], batch_->size[0]);
  // Image right is the subject's left: the avatar (facing +z) moves to its left, -x.
  EXPECT_NEAR(on.root_position.x, -0.020f, 1e-4f);
  EXPECT_NEAR(on.bone_position["Head"].x, 0.0f, 1e-6f);
}

}  // namespace
}  // namespace myoface::sinks
