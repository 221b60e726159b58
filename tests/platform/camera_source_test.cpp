// The real libcamera CameraManager on this machine: it must start, and "no camera" must be
// a clean, explanatory error. Streaming needs a device and is skipped without one.
#include <gtest/gtest.h>

#include <cstring>

#include "myoface/platform/input/camera_source.h"

namespace myoface::platform {
namespace {

TEST(CameraSource, ListCamerasStartsTheRealCameraManager) {
  if (!CameraSupportBuiltIn()) GTEST_SKIP() << "built without libcamera";
  std::vector<CameraInfo> cameras;
  const Status st = ListCameras(&cameras);
  ASSERT_TRUE(st.ok()) << st.message();
  for (const CameraInfo& c : cameras) {
    EXPECT_FALSE(c.id.empty());
    std::printf("[ info ] camera %d: %s (%s), %zu formats\n", c.index, c.id.c_str(),
                c.model.c_str(), c.formats.size());
  }
}

TEST(CameraSource, OpenWithoutCamerasSaysWhatLibcameraSees) {
  if (!CameraSupportBuiltIn()) GTEST_SKIP() << "built without libcamera";
  std::vector<CameraInfo> cameras;
  ASSERT_TRUE(ListCameras(&cameras).ok());
  CameraSourceOptions options;
  options.camera_index = static_cast<int>(cameras.size());  // one past the end: never exists
  auto source = MakeCameraSource(options);
  const Status st = source->Open();
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  if (cameras.empty()) {
    EXPECT_NE(std::strstr(st.message(), "libcamera sees no cameras"), nullptr) << st.message();
  } else {
    EXPECT_NE(std::strstr(st.message(), cameras[0].id.c_str()), nullptr) << st.message();
  }
  source->Close();
  source->Close();  // twice is fine
  // By id, too.
  options.camera_id = "no-such-camera";
  auto by_id = MakeCameraSource(options);
  EXPECT_EQ(by_id->Open().code(), StatusCode::kNotFound);
  // Not opened: Next() is fatal with a reason, not a crash.
  GrayView view;
  Status why;
  EXPECT_EQ(by_id->Next(&view, &why), FrameResult::kFatal);
  EXPECT_FALSE(why.ok());
}

TEST(CameraSource, StreamsFramesFromTheFirstCamera) {
  if (!CameraSupportBuiltIn()) GTEST_SKIP() << "built without libcamera";
  std::vector<CameraInfo> cameras;
  ASSERT_TRUE(ListCameras(&cameras).ok());
  if (cameras.empty()) GTEST_SKIP() << "no camera attached (libcamera sees none)";
  CameraSourceOptions options;
  options.width = 640;
  options.height = 480;
  auto source = MakeCameraSource(options);
  const Status st = source->Open();
  if (st.code() == StatusCode::kUnavailable) GTEST_SKIP() << st.message();  // in use, etc.
  ASSERT_TRUE(st.ok()) << st.message();
  int frames = 0;
  for (int i = 0; i < 60 && frames < 10; ++i) {
    GrayView view;
    Status why;
    const FrameResult r = source->Next(&view, &why);
    ASSERT_NE(r, FrameResult::kFatal) << why.message();
    if (r == FrameResult::kFrame) {
      EXPECT_GT(view.width, 0);
      EXPECT_GE(view.stride_bytes, view.width);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 10);
  source->Close();
}

}  // namespace
}  // namespace myoface::platform
