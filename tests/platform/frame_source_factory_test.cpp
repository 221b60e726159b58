// MakeFrameSource: the --input string picks the right source.
#include <gtest/gtest.h>

#include <cstring>

#include "myoface/platform/input/frame_source_factory.h"
#include "test_files.h"

namespace myoface::platform {
namespace {

TEST(FrameSourceFactory, PicksSourceBySpec) {
  EXPECT_TRUE(IsCameraSpec("camera"));
  EXPECT_TRUE(IsCameraSpec("camera:1"));
  EXPECT_FALSE(IsCameraSpec("cameras.png"));
  const std::string dir = test::ScratchDir("factory");
  test::WriteText(dir + "/a.y4m", "YUV4MPEG2 W4 H2 Cmono\nFRAME\n12345678");
  test::WriteText(dir + "/b.pgm", "P5\n2 1\n255\nAB");
  FrameSourceOptions options;
  GrayView v;
  Status why;
  auto y4m = MakeFrameSource(dir + "/a.y4m", options);
  ASSERT_TRUE(y4m->Open().ok());
  ASSERT_EQ(y4m->Next(&v, &why), FrameResult::kFrame);
  EXPECT_EQ(v.width, 4);
  EXPECT_EQ(v.data[0], '1');
  auto image = MakeFrameSource(dir + "/*.pgm", options);
  ASSERT_TRUE(image->Open().ok());
  ASSERT_EQ(image->Next(&v, &why), FrameResult::kFrame);
  EXPECT_EQ(v.data[1], 'B');
  auto camera = MakeFrameSource("camera:no-such-id", options);
  const Status st = camera->Open();
  EXPECT_FALSE(st.ok());
  std::printf("[ info ] camera:no-such-id -> %s\n", st.message());
}

}  // namespace
}  // namespace myoface::platform
