// Our OpenSeeFace packets read by a decoder written from OpenSeeFace's own receiver
// (Unity/OpenSee.cs, OpenSeeIKTarget.cs, Examples/OpenSeeVRMDriver.cs: opensee_reader.h),
// for the six cases of receiver_scene.h, against what OpenSeeFace's own tracker would
// send for the same face (built here from tracker.py's face model and conventions).
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "myoface/platform/sinks/openseeface_encoder.h"
#include "opensee_reader.h"
#include "receiver_scene.h"

namespace myoface::sinks {
namespace {

using test::Case;
using test::OpenSeeData;
using test::ReceiverScene;
namespace unity = test::unity;

// What facetracker.py sends as the quaternion of its rotation matrix m (tracker.py
// matrix_to_quaternion), written here from that function.
unity::Quaternion TrackerQuaternion(const double m[3][3]) {
  double t, q[4];
  if (m[2][2] < 0) {
    if (m[0][0] > m[1][1]) {
      t = 1 + m[0][0] - m[1][1] - m[2][2];
      q[0] = t, q[1] = m[0][1] + m[1][0], q[2] = m[2][0] + m[0][2], q[3] = m[1][2] - m[2][1];
    } else {
      t = 1 - m[0][0] + m[1][1] - m[2][2];
      q[0] = m[0][1] + m[1][0], q[1] = t, q[2] = m[1][2] + m[2][1], q[3] = m[2][0] - m[0][2];
    }
  } else if (m[0][0] < -m[1][1]) {
    t = 1 - m[0][0] - m[1][1] + m[2][2];
    q[0] = m[2][0] + m[0][2], q[1] = m[1][2] + m[2][1], q[2] = t, q[3] = m[0][1] - m[1][0];
  } else {
    t = 1 + m[0][0] + m[1][1] + m[2][2];
    q[0] = m[1][2] - m[2][1], q[1] = m[2][0] - m[0][2], q[2] = m[0][1] - m[1][0], q[3] = t;
  }
  const double k = 0.5 / std::sqrt(t);
  return {static_cast<float>(q[0] * k), static_cast<float>(q[1] * k), static_cast<float>(q[2] * k),
          static_cast<float>(q[3] * k)};
}

// OpenSeeFace's rotation matrix for a frontal face: its model (tracker.py face_3d) has
// point 0 (the subject's right jaw) at +x, the brows at +y and the nose tip in front
// (+z); its camera axes are (image row, image column, depth) because its landmarks are
// (row, column) (Tracker.landmarks: t_x from the heatmap row). A frontal face puts model
// +x at image left (-column), +y up (-row), +z towards the camera (-depth).
void OsfFrontal(double m[3][3]) {
  const double f[3][3] = {{0, -1, 0}, {-1, 0, 0}, {0, 0, -1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = f[i][j];
}
// Frontal * a rotation about the model's own axis `axis` (0 x, 1 y) by `deg`.
void OsfPosed(int axis, double deg, double m[3][3]) {
  double f[3][3];
  OsfFrontal(f);
  const double c = std::cos(deg * M_PI / 180), s = std::sin(deg * M_PI / 180);
  double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  if (axis == 0) r[1][1] = c, r[1][2] = -s, r[2][1] = s, r[2][2] = c;
  if (axis == 1) r[0][0] = c, r[0][2] = s, r[2][0] = -s, r[2][2] = c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = f[i][0] * r[0][j] + f[i][1] * r[1][j] + f[i][2] * r[2][j];
}
// OpenSeeIKTarget's convertedQuaternion of a raw quaternion.
unity::Quaternion Converted(const unity::Quaternion& raw) { return {-raw.y, -raw.x, raw.z, raw.w}; }

class OpenSeeFaceReceiver : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(scene_.Load());
    ASSERT_TRUE(enc_.Init(scene_.names(), EncoderOptions{}).ok());
  }
  // Encodes the case and reads it as OpenSee.cs does.
  OpenSeeData Read(Case c, double time_s = 1.0) {
    StreamFrame f = scene_.Pose(c, time_s);
    EXPECT_TRUE(enc_.Encode(f, batch_.get()).ok());
    EXPECT_EQ(batch_->count, 1);
    OpenSeeData d[2];
    EXPECT_EQ(test::ReadOpenSeePackets(batch_->data[0], batch_->size[0], d, 2), 1)
        << "OpenSee.cs took no face";
    return d[0];
  }
  ReceiverScene scene_;
  OpenSeeFaceEncoder enc_;
  std::unique_ptr<DatagramBatch> batch_ = std::make_unique<DatagramBatch>();
};

float AngleMod360(float a, float b) {
  float d = std::fmod(std::fabs(a - b), 360.0f);
  return d > 180 ? 360 - d : d;
}

TEST_F(OpenSeeFaceReceiver, FrontalCentredFaceReadsAsOpenSeeFacesOwnFrontalFace) {
  OpenSeeData d = Read(Case::kFrontal);
  double m[3][3];
  OsfFrontal(m);
  const unity::Quaternion own = TrackerQuaternion(m);
  EXPECT_LT(unity::Angle(d.rawQuaternion, own), 0.5f)
      << d.rawQuaternion.x << " " << d.rawQuaternion.y << " " << d.rawQuaternion.z << " "
      << d.rawQuaternion.w;
  // cv2.RQDecomp3x3 of that matrix, worked through OpenCV's Givens steps by hand: Qx = Qy
  // = I, Qz = [[0,-1,0],[1,0,0],[0,0,1]], then R(0,0) < 0 <= R(1,1) transposes Qz and
  // flips Qy: angles (0, 180, 90). OpenSee.cs negates y and shifts: rotation (-180, ., 0).
  EXPECT_LT(AngleMod360(d.rawEuler.x, 0.0f), 0.5f) << d.rawEuler.x;
  EXPECT_LT(AngleMod360(d.rawEuler.y, 180.0f), 0.5f) << d.rawEuler.y;
  EXPECT_LT(AngleMod360(d.rawEuler.z, 90.0f), 0.5f) << d.rawEuler.z;
  EXPECT_LT(AngleMod360(d.rotation.x, -180.0f), 0.5f) << d.rotation.x;
  EXPECT_LT(AngleMod360(d.rotation.z, 0.0f), 0.5f) << d.rotation.z;
  // Centred on a square image: OpenSeeFace's principal point, so no lateral offset.
  EXPECT_TRUE(d.got3DPoints);
  EXPECT_GT(-d.translation.z, 0.5f) << "depth, OpenSeeFace units (a face ~0.9 units wide)";
  EXPECT_LT(std::fabs(d.translation.x), 0.01f * -d.translation.z);
  EXPECT_LT(std::fabs(d.translation.y), 0.01f * -d.translation.z);
  EXPECT_EQ(d.cameraResolution.x, 640.0f);
  // Its 66-point layout in the image: 0 is on the image's left, 16 on its right, 8 (chin)
  // lowest; 58 and 62 are the mouth corners (right, left).
  EXPECT_LT(d.points[0].x, d.points[16].x);
  for (int k = 0; k < 66; ++k) EXPECT_LE(d.points[k].y, d.points[8].y + 0.01f) << k;
  EXPECT_LT(d.points[58].x, d.points[62].x);
  EXPECT_LT(d.points[58].x, d.points[48].x)
      << "58 is the outer corner, 48 the first upper-lip point";
  // Its 3D points: face frame, x towards the subject's right, y up, nose tip at 0.
  EXPECT_GT(d.points3D[0].x, 0.3f);
  EXPECT_LT(d.points3D[16].x, -0.3f);
  EXPECT_GT(d.points3D[27].y, 0.2f);
  EXPECT_NEAR(d.points3D[30].x, 0.0f, 1e-4f);
  EXPECT_NEAR(d.points3D[30].y, 0.0f, 1e-4f);
  // Widths normalised as normalize_pts3d does, to face_3d's 0.91 (0-16) and 0.185 (eyes)
  // on average: our rig's proportions differ from face_3d's a little.
  EXPECT_NEAR(d.points3D[0].x - d.points3D[16].x, 0.91f, 0.25f);
  EXPECT_NEAR(d.points3D[36].x - d.points3D[39].x, 0.185f, 0.05f);
  // Eyeballs behind the eyes; pupils in front of them; eyes open, nothing moving.
  EXPECT_GT(d.points3D[68].z, d.points3D[66].z + 0.03f)
      << "OpenSee.cs z is -z: the eyeball is further";
  EXPECT_NEAR(d.rightEyeOpen, 1.0f, 1e-6f);
  EXPECT_NEAR(d.leftEyeOpen, 1.0f, 1e-6f);
  EXPECT_NEAR(d.EyeLeft, 0.0f, 1e-6f);
  EXPECT_NEAR(d.EyeRight, 0.0f, 1e-6f);
  EXPECT_NEAR(d.MouthOpen, 0.0f, 1e-6f);
}

TEST_F(OpenSeeFaceReceiver, YawAndPitchShowAsOpenSeeFacesOwnAfterIkCalibration) {
  struct Turn {
    Case c;
    int axis;
    double osf_deg;  // the same head motion on OpenSeeFace's model
    const char* what;
  };
  // Our yaw +20 turns the nose to the subject's left = OpenSeeFace's -x: -20 about its y.
  // Our pitch +20 looks down = its nose to -y: +20 about its x.
  for (const Turn& t : {Turn{Case::kYaw20, 1, -20, "yaw"}, Turn{Case::kPitch20, 0, 20, "pitch"}}) {
    test::OpenSeeIkTarget ik;
    ASSERT_TRUE(ik.Update(Read(Case::kFrontal, 1.0)));
    ASSERT_TRUE(ik.Update(Read(t.c, 1.1)));
    const unity::Quaternion shown = ik.localRotation();
    double f[3][3], m[3][3];
    OsfFrontal(f);
    OsfPosed(t.axis, t.osf_deg, m);
    const unity::Quaternion own = unity::Mul(Converted(TrackerQuaternion(m)),
                                             unity::Inverse(Converted(TrackerQuaternion(f))));
    EXPECT_LT(unity::Angle(shown, own), 0.5f) << t.what;
    EXPECT_NEAR(unity::Angle(shown, unity::Quaternion{}), 20.0f, 0.5f) << t.what;
    // The IK target's forward moves sideways for a yaw, up/down for a pitch, as with
    // OpenSeeFace's own packets.
    const unity::Vector3 fwd = unity::Rotate(shown, {0, 0, 1}),
                         own_fwd = unity::Rotate(own, {0, 0, 1});
    EXPECT_NEAR(fwd.x, own_fwd.x, 0.01f) << t.what;
    EXPECT_NEAR(fwd.y, own_fwd.y, 0.01f) << t.what;
    EXPECT_GT(std::fabs(t.axis == 1 ? fwd.x : fwd.y), 0.3f) << t.what << ": a turn is not a nod";
  }
}

TEST_F(OpenSeeFaceReceiver, LeftEyeBlinkClosesTheLeftEyeOnly) {
  OpenSeeData d = Read(Case::kBlinkLeft);
  EXPECT_NEAR(d.leftEyeOpen, 0.0f, 1e-6f);
  EXPECT_NEAR(d.rightEyeOpen, 1.0f, 1e-6f);
  EXPECT_EQ(test::VrmDriverBlink(d.leftEyeOpen), 1.0f) << "Blink_L fully";
  EXPECT_EQ(test::VrmDriverBlink(d.rightEyeOpen), 0.0f);
  // Features: -1 closed, 0 usual (OpenSee.cs's tooltips, tracker.py's eye_blink).
  EXPECT_NEAR(d.EyeLeft, -1.0f, 1e-6f);
  EXPECT_NEAR(d.EyeRight, 0.0f, 1e-6f);
  // The lid landmarks of the subject's left eye (42-47, image right) closed.
  EXPECT_LT(std::fabs(d.points[43].y - d.points[47].y), 1.5f);
  EXPECT_GT(std::fabs(d.points[37].y - d.points[41].y), 3.0f);
}

TEST_F(OpenSeeFaceReceiver, OpenJawOpensTheMouth) {
  OpenSeeData closed = Read(Case::kFrontal);
  OpenSeeData d = Read(Case::kJawOpen);
  EXPECT_NEAR(d.MouthOpen, 1.0f, 1e-6f) << "OpenSeeVRMDriver: JAWOPEN = MouthOpen";
  // OpenSeeFace's inner lips: 60 upper middle, 64 lower middle.
  EXPECT_GT(d.points[64].y - d.points[60].y, 10.0f);
  EXPECT_LT(std::fabs(closed.points[64].y - closed.points[60].y), 5.0f);
  EXPECT_GT(d.points[8].y - closed.points[8].y, 10.0f) << "chin down";
}

TEST_F(OpenSeeFaceReceiver, GazeLeftLooksLeftInTheVrmDriver) {
  float lr = 0, ud = 0;
  test::VrmDriverLook(Read(Case::kFrontal), &lr, &ud);
  EXPECT_NEAR(lr, 0.0f, 0.05f);
  EXPECT_NEAR(ud, 0.0f, 0.05f);
  test::VrmDriverLook(Read(Case::kGazeLeft), &lr, &ud);
  EXPECT_GT(lr, 0.3f) << "LookLeft";
  EXPECT_NEAR(ud, 0.0f, 0.05f);
}

TEST_F(OpenSeeFaceReceiver, PupilsWhereFoundElseOpenSeeFacesFallback) {
  OpenSeeData d = Read(Case::kFrontal);
  EXPECT_EQ(d.confidence[66], 0.0f);
  EXPECT_EQ(d.points[66].x, 0.0f);
  FaceState& s = scene_.state();
  StreamFrame f = scene_.Pose(Case::kFrontal, 2.0);
  s.eye_right.pupil_found = true;
  s.eye_right.pupil_x_px = 290;
  s.eye_right.pupil_y_px = 250;
  ASSERT_TRUE(enc_.Encode(f, batch_.get()).ok());
  OpenSeeData e[1];
  ASSERT_EQ(test::ReadOpenSeePackets(batch_->data[0], batch_->size[0], e, 1), 1);
  EXPECT_EQ(e[0].points[66].x, 290.0f) << "column first";
  EXPECT_EQ(e[0].points[66].y, 250.0f);
  EXPECT_EQ(e[0].confidence[66], 1.0f);
  EXPECT_EQ(e[0].confidence[67], 0.0f);
}

TEST_F(OpenSeeFaceReceiver, TimeOnlyIncreasesSoTheIkTargetNeverStalls) {
  test::OpenSeeIkTarget ik;
  int taken = 0;
  double last = -1;
  for (double t : {5.0, 5.033, 5.066, 0.0, 0.033, 0.066}) {  // the source restarts
    OpenSeeData d = Read(Case::kFrontal, t);
    EXPECT_GT(d.time, last);
    last = d.time;
    taken += ik.Update(d) ? 1 : 0;
  }
  EXPECT_EQ(taken, 6);
}

TEST_F(OpenSeeFaceReceiver, NoFaceSendsNothing) {
  StreamFrame f = scene_.Pose(Case::kFrontal);
  scene_.state().valid = false;
  scene_.state().holding = false;
  ASSERT_TRUE(enc_.Encode(f, batch_.get()).ok());
  EXPECT_EQ(batch_->count, 0);
  scene_.state().holding = true;  // the last good state, kept
  ASSERT_TRUE(enc_.Encode(f, batch_.get()).ok());
  EXPECT_EQ(batch_->count, 1);
}

}  // namespace
}  // namespace myoface::sinks
