// Camera frame conversion with in-memory buffers: every layout, strides with padding,
// short buffers, layout validation.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "alloc_counter.h"
#include "myoface/platform/input/camera_frame.h"

namespace myoface::platform {
namespace {

constexpr int kW = 6, kH = 4, kStridePad = 8;  // rows padded as ISPs do

uint8_t ExpectedY(int r, int c) { return static_cast<uint8_t>(16 + 10 * r + c); }

TEST(CameraFrame, YPlaneIsZeroCopyWithStride) {
  const int stride = kW + kStridePad;
  // NV12: Y plane then interleaved UV; only the Y plane matters.
  std::vector<uint8_t> buf(static_cast<size_t>(stride) * kH * 3 / 2, 0xEE);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) buf[r * stride + c] = ExpectedY(r, c);
  CameraFrameLayout layout{CameraPixelLayout::kYuvPlanar, kW, kH, stride};
  ASSERT_TRUE(ValidateCameraLayout(layout, 640, 480).ok());
  EXPECT_EQ(ScratchBytes(layout), 0u);
  GrayView v;
  test::AllocCounter counter;
  ASSERT_TRUE(GrayFromCameraPlane(layout, buf.data(), buf.size(), nullptr, 0, &v).ok());
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(v.data, buf.data());  // no copy
  EXPECT_EQ(v.stride_bytes, stride);
  EXPECT_EQ(v.data[3 * stride + 5], ExpectedY(3, 5));
}

struct PackedCase {
  CameraPixelLayout layout;
  int bpp;
  // Writes pixel (r, c) with luma y into p (bpp bytes), such that the gray value is known.
  void (*write)(uint8_t* p, int c, uint8_t y);
  const char* name;
};

// Packed YUV: Y at its position, chroma bytes set to garbage to prove they are ignored.
void WriteYuyv(uint8_t* p, int c, uint8_t y) {
  p[0] = y;
  p[1] = static_cast<uint8_t>(c % 2 ? 0x33 : 0x77);
}
void WriteUyvy(uint8_t* p, int c, uint8_t y) {
  p[0] = static_cast<uint8_t>(c % 2 ? 0x33 : 0x77);
  p[1] = y;
}
// RGB with R = G = B = y: the luma weights sum to 256, so gray == y exactly.
void WriteGray3(uint8_t* p, int, uint8_t y) { p[0] = p[1] = p[2] = y; }
void WriteGray4(uint8_t* p, int, uint8_t y) {
  p[0] = p[1] = p[2] = y;
  p[3] = 0xAB;
}

class CameraPacked : public ::testing::TestWithParam<PackedCase> {};

TEST_P(CameraPacked, ConvertsToExpectedLuma) {
  const PackedCase pc = GetParam();
  const int stride = kW * pc.bpp + kStridePad;
  std::vector<uint8_t> buf(static_cast<size_t>(stride) * kH, 0xEE);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) pc.write(&buf[r * stride + c * pc.bpp], c, ExpectedY(r, c));
  CameraFrameLayout layout{pc.layout, kW, kH, stride};
  ASSERT_TRUE(ValidateCameraLayout(layout, 640, 480).ok());
  ASSERT_EQ(ScratchBytes(layout), static_cast<size_t>(kW * kH));
  std::vector<uint8_t> scratch(ScratchBytes(layout));
  GrayView v;
  test::AllocCounter counter;
  ASSERT_TRUE(
      GrayFromCameraPlane(layout, buf.data(), buf.size(), scratch.data(), scratch.size(), &v).ok());
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(v.data, scratch.data());
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c)
      EXPECT_EQ(v.data[r * v.stride_bytes + c], ExpectedY(r, c)) << r << "," << c;
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, CameraPacked,
    ::testing::Values(PackedCase{CameraPixelLayout::kYuyv, 2, WriteYuyv, "yuyv"},
                      PackedCase{CameraPixelLayout::kUyvy, 2, WriteUyvy, "uyvy"},
                      PackedCase{CameraPixelLayout::kBgr24, 3, WriteGray3, "bgr24"},
                      PackedCase{CameraPixelLayout::kRgb24, 3, WriteGray3, "rgb24"},
                      PackedCase{CameraPixelLayout::kBgrx32, 4, WriteGray4, "bgrx32"},
                      PackedCase{CameraPixelLayout::kRgbx32, 4, WriteGray4, "rgbx32"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(CameraFrame, RgbChannelOrderMatters) {
  // One pure-red pixel: in BGR24 memory order red is byte 2, in RGB24 byte 0.
  const uint8_t bgr[3] = {0, 0, 200}, rgb[3] = {200, 0, 0};
  uint8_t out = 0;
  GrayView v;
  ASSERT_TRUE(GrayFromCameraPlane({CameraPixelLayout::kBgr24, 1, 1, 3}, bgr, 3, &out, 1, &v).ok());
  EXPECT_EQ(out, (77 * 200) >> 8);
  ASSERT_TRUE(GrayFromCameraPlane({CameraPixelLayout::kRgb24, 1, 1, 3}, rgb, 3, &out, 1, &v).ok());
  EXPECT_EQ(out, (77 * 200) >> 8);
  ASSERT_TRUE(GrayFromCameraPlane({CameraPixelLayout::kRgb24, 1, 1, 3}, bgr, 3, &out, 1, &v).ok());
  EXPECT_EQ(out, (29 * 200) >> 8);  // blue weight when the order is wrong
}

TEST(CameraFrame, ShortBufferAndBadLayoutsAreErrors) {
  std::vector<uint8_t> buf(100);
  GrayView v;
  // 6x4 Y at stride 14 needs 14*3 + 6 = 48 bytes.
  CameraFrameLayout layout{CameraPixelLayout::kY8, kW, kH, 14};
  EXPECT_TRUE(GrayFromCameraPlane(layout, buf.data(), 48, nullptr, 0, &v).ok());
  Status st = GrayFromCameraPlane(layout, buf.data(), 47, nullptr, 0, &v);
  EXPECT_EQ(st.code(), StatusCode::kCorrupt);
  EXPECT_NE(std::strstr(st.message(), "needs 48"), nullptr) << st.message();
  // Conversion without enough scratch.
  uint8_t small[4];
  st = GrayFromCameraPlane({CameraPixelLayout::kYuyv, kW, kH, 12}, buf.data(), 100, small, 4, &v);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  // Validation.
  EXPECT_EQ(ValidateCameraLayout({CameraPixelLayout::kUnsupported, 8, 8, 8}, 64, 64).code(),
            StatusCode::kUnavailable);
  st = ValidateCameraLayout({CameraPixelLayout::kYuyv, 8, 8, 15}, 64, 64);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "stride 15"), nullptr) << st.message();
  st = ValidateCameraLayout({CameraPixelLayout::kY8, 1280, 720, 1280}, 640, 480);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "1280x720"), nullptr) << st.message();
  EXPECT_EQ(ValidateCameraLayout({CameraPixelLayout::kY8, 0, 8, 8}, 64, 64).code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace myoface::platform
