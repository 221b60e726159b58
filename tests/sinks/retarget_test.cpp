// The retargeting module on its own: per-side muscles normalised by their ranges, the AU
// fallback, the shapes it does not estimate, VRM blink/look arithmetic, non-finite input,
// and no allocation per frame. Expected values are worked out by hand from the rules in
// docs/protocol.md ("Retargeting").
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/platform/sinks/retarget.h"

namespace myoface::sinks {
namespace {

struct Rig {
  const char* muscles[6] = {"zygomatic_major_L", "zygomatic_major_R", "blink_L",
                            "blink_R",           "corrugator_L",      "jaw"};
  float lo[6] = {0, 0, -0.3f, -0.3f, 0, 0};
  float hi[6] = {10, 10, 1, 1, 10, 1};
  int aus[3] = {12, 4, 20};
  StreamNames names(bool ranges) const {
    StreamNames n;
    n.num_muscles = 6;
    n.muscle_names = muscles;
    n.num_action_units = 3;
    n.au_numbers = aus;
    if (ranges) {
      n.muscle_range_lo = lo;
      n.muscle_range_hi = hi;
    }
    return n;
  }
  FaceState State() const {
    FaceState s;
    s.valid = true;
    s.num_muscles = 6;
    s.num_action_units = 3;
    for (int i = 0; i < 3; ++i) s.au_number[i] = aus[i];
    return s;
  }
};

TEST(Retarget, PerSideMusclesNormalisedByTheirRange) {
  Rig rig;
  Retargeter r;
  ASSERT_TRUE(r.Init(rig.names(true)).ok());
  FaceState s = rig.State();
  s.contraction[0] = 5.0f;    // zygomatic_major_L: half of [0, 10]
  s.contraction[3] = -0.15f;  // blink_R: half of the negative range (AU5, eye wide)
  s.contraction[4] = 2.5f;    // corrugator_L: a quarter
  s.au_intensity[0] = 0.9f;   // AU12 bilateral: ignored where the muscle exists
  ReceiverValues v;
  r.Compute(s, &v);
  EXPECT_FLOAT_EQ(v.arkit[kMouthSmileLeft], 0.5f);
  EXPECT_FLOAT_EQ(v.arkit[kMouthSmileRight], 0.0f);
  EXPECT_FLOAT_EQ(v.arkit[kEyeWideRight], 0.5f);
  EXPECT_FLOAT_EQ(v.arkit[kEyeWideLeft], 0.0f);
  EXPECT_FLOAT_EQ(v.arkit[kBrowDownLeft], 0.25f);
  EXPECT_FLOAT_EQ(v.arkit[kBrowDownRight], 0.0f) << "no corrugator_R, no AU4 value";
  // OpenSeeFace: left mouth corner up 0.5, left brow updown -0.25, right eye +0.5 wide.
  EXPECT_FLOAT_EQ(v.osf_features[8], 0.5f);
  EXPECT_FLOAT_EQ(v.osf_features[3], -0.25f);
  EXPECT_FLOAT_EQ(v.osf_features[1], 0.5f);
}

TEST(Retarget, WithoutRangesTheBilateralAuIsUsed) {
  Rig rig;
  Retargeter r;
  ASSERT_TRUE(r.Init(rig.names(false)).ok());
  FaceState s = rig.State();
  s.contraction[0] = 5.0f;
  s.au_intensity[0] = 0.75f;  // AU12
  ReceiverValues v;
  r.Compute(s, &v);
  EXPECT_FLOAT_EQ(v.arkit[kMouthSmileLeft], 0.75f);
  EXPECT_FLOAT_EQ(v.arkit[kMouthSmileRight], 0.75f);
  EXPECT_FALSE(r.estimated(kEyeWideLeft)) << "AU5 neither a muscle with a range nor listed";
}

TEST(Retarget, TheFourteenUnestimatedShapesStayZero) {
  Rig rig;
  Retargeter r;
  ASSERT_TRUE(r.Init(rig.names(true)).ok());
  const ArkitShape never[] = {kJawForward,      kJawLeft,        kJawRight,        kMouthClose,
                              kMouthLeft,       kMouthRight,     kMouthRollLower,  kMouthRollUpper,
                              kMouthShrugUpper, kMouthPressLeft, kMouthPressRight, kCheekPuff,
                              kTongueOut,       kMouthFunnel};
  FaceState s = rig.State();
  for (int m = 0; m < 6; ++m) s.contraction[m] = rig.hi[m];
  for (int a = 0; a < 3; ++a) s.au_intensity[a] = 1;
  s.jaw_open = 1;
  ReceiverValues v;
  r.Compute(s, &v);
  for (ArkitShape k : never) {
    EXPECT_FALSE(r.estimated(k)) << kArkitShapeNames[k];
    EXPECT_EQ(v.arkit[k], 0.0f) << kArkitShapeNames[k];
  }
  EXPECT_TRUE(r.estimated(kJawOpen));
  EXPECT_FLOAT_EQ(v.arkit[kJawOpen], 1.0f);
}

TEST(Retarget, BlinksShareTheCommonClosureAndLooksFollowTheGaze) {
  Rig rig;
  Retargeter r;
  ASSERT_TRUE(r.Init(rig.names(true)).ok());
  FaceState s = rig.State();
  s.eye_closure_left = 0.75f;
  s.eye_closure_right = 0.25f;
  s.eye_left.gaze_valid = true;
  s.eye_left.gaze_yaw_deg = -15;  // towards the subject's right
  s.eye_left.gaze_pitch_deg = 12.5f;
  ReceiverValues v;
  r.Compute(s, &v);
  // VRM 0.x order: Joy Angry Sorrow Fun A I U E O Blink Blink_L Blink_R LookUp LookDown LookLeft
  // LookRight
  EXPECT_FLOAT_EQ(v.vrm0[9], 0.25f);
  EXPECT_FLOAT_EQ(v.vrm0[10], 0.5f);
  EXPECT_FLOAT_EQ(v.vrm0[11], 0.0f);
  EXPECT_FLOAT_EQ(v.vrm0[12], 0.5f) << "12.5 of 25 degrees up";
  EXPECT_FLOAT_EQ(v.vrm0[15], 0.5f) << "15 of 30 degrees to the right";
  EXPECT_FLOAT_EQ(v.vrm0[14], 0.0f);
  EXPECT_FLOAT_EQ(v.arkit[kEyeLookInLeft], 0.5f) << "the left eye turning right turns inwards";
  EXPECT_FLOAT_EQ(v.arkit[kEyeLookUpLeft], 0.5f);
  EXPECT_FLOAT_EQ(v.arkit[kEyeLookInRight], 0.0f) << "the right eye has no gaze";
  EXPECT_FLOAT_EQ(v.arkit[kEyeBlinkLeft], 0.75f);
  EXPECT_FLOAT_EQ(v.osf_features[0], -0.75f) << "OpenSeeFace eye_l: open - 1";
  // The eyes stage's openness, when smaller, wins.
  s.eye_right.openness = 0.5f;
  r.Compute(s, &v);
  EXPECT_FLOAT_EQ(v.eye_open_right, 0.5f);
}

TEST(Retarget, NonFiniteInputGivesFiniteValuesAndNoAllocation) {
  Rig rig;
  Retargeter r;
  ASSERT_TRUE(r.Init(rig.names(true)).ok());
  FaceState s = rig.State();
  s.contraction[0] = NAN;
  s.eye_closure_left = INFINITY;
  s.jaw_open = NAN;
  s.pose.quat_wxyz[0] = NAN;
  s.eye_left.gaze_valid = true;
  s.eye_left.gaze_yaw_deg = NAN;
  ReceiverValues v;
  uint64_t allocations;
  {
    test::AllocCounter counter;
    r.Compute(s, &v);
    allocations = counter.count();
  }
  if (test::CountsMalloc()) {
    EXPECT_EQ(allocations, 0u);
  }
  for (float x : v.arkit) EXPECT_TRUE(std::isfinite(x));
  for (float x : v.vrm0) EXPECT_TRUE(std::isfinite(x));
  for (float x : v.osf_features) EXPECT_TRUE(std::isfinite(x));
  for (float x : v.head_unity_xyzw) EXPECT_TRUE(std::isfinite(x));
}

TEST(Retarget, NameSetsParse) {
  VmcNames n;
  ASSERT_TRUE(ParseVmcNames("arkit", &n));
  EXPECT_EQ(n, VmcNames::kArkit);
  EXPECT_FALSE(ParseVmcNames("vrm2", &n));
  for (const char* name : kVrm0ShapeNames)
    EXPECT_STRNE(name, "Surprised") << "not a VRM 0.x preset";
}

}  // namespace
}  // namespace myoface::sinks
