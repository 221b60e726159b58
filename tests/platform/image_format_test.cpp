// The image format gate in front of stb_image (platform/input/src/image_format.h): files
// stb would decode by content in a format we do not support, and files shorter than their
// header says, made here byte by byte. Each was a crash, a hang or uninitialised heap in
// the frame with Debian's stb_image 2.27 (reproduced with a stb-only program before the
// gate existed); now each is skipped naming the file, and the sequence goes on.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "myoface/platform/input/image_source.h"
#include "test_files.h"

namespace myoface::platform {
namespace {

using Bytes = std::vector<uint8_t>;

void Append(Bytes* b, const std::string& s) { b->insert(b->end(), s.begin(), s.end()); }
void Le16(Bytes* b, unsigned v) {
  b->push_back(static_cast<uint8_t>(v));
  b->push_back(static_cast<uint8_t>(v >> 8));
}
void Le32(Bytes* b, uint32_t v) {
  Le16(b, v & 0xffff);
  Le16(b, v >> 16);
}
void Be16(Bytes* b, unsigned v) {
  b->push_back(static_cast<uint8_t>(v >> 8));
  b->push_back(static_cast<uint8_t>(v));
}

Bytes Pgm(int width, int height, uint8_t value) {
  Bytes b;
  Append(&b, "P5\n" + std::to_string(width) + " " + std::to_string(height) + "\n255\n");
  b.resize(b.size() + static_cast<size_t>(width) * static_cast<size_t>(height), value);
  return b;
}

// An uncompressed 8-bit gray TGA (image type 3) with `pixels` bytes of data.
Bytes TgaGray(int width, int height, size_t pixels, uint8_t value) {
  Bytes b = {0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  Le16(&b, static_cast<unsigned>(width));
  Le16(&b, static_cast<unsigned>(height));
  b.push_back(8);
  b.push_back(0x20);  // top-left origin
  b.resize(b.size() + pixels, value);
  return b;
}

// A 24-bit BMP (BITMAPINFOHEADER) whose rows are all `value`, with `rows` rows present.
Bytes Bmp24(int width, int height, int rows, uint8_t value) {
  const uint32_t row = static_cast<uint32_t>((width * 3 + 3) / 4 * 4);
  Bytes b;
  Append(&b, "BM");
  Le32(&b, 54 + row * static_cast<uint32_t>(height));
  Le32(&b, 0);
  Le32(&b, 54);  // pixel data offset
  Le32(&b, 40);
  Le32(&b, static_cast<uint32_t>(width));
  Le32(&b, static_cast<uint32_t>(height));
  Le16(&b, 1);
  Le16(&b, 24);
  for (int i = 0; i < 6; ++i) Le32(&b, 0);
  b.resize(b.size() + row * static_cast<uint32_t>(rows), value);
  return b;
}

// A baseline JPEG frame header (one 16x16 component) with a quantisation table and no
// scan at all: stb 2.27 returns its unwritten sample buffer as the image.
Bytes JpegWithoutScan() {
  Bytes b = {0xFF, 0xD8, 0xFF, 0xDB};
  Be16(&b, 67);
  b.push_back(0);
  b.resize(b.size() + 64, 1);
  b.insert(b.end(), {0xFF, 0xC0});
  Be16(&b, 11);
  b.push_back(8);
  Be16(&b, 16);
  Be16(&b, 16);
  b.insert(b.end(), {1, 1, 0x11, 0, 0xFF, 0xD9});
  return b;
}

// Writes `bad` as `name` next to a good 4x4 PGM sorted after it; the bad file must be
// skipped with its name and `reason` in the message, the good one must decode.
void ExpectRefusedThenGoodFrame(const std::string& dir, const std::string& name, const Bytes& bad,
                                const char* reason) {
  test::WriteBytes(dir + "/" + name, bad);
  test::WriteBytes(dir + "/zz_good.pgm", Pgm(4, 4, 99));
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kSkipped) << name;
  EXPECT_NE(std::strstr(why.message(), name.c_str()), nullptr) << why.message();
  EXPECT_NE(std::strstr(why.message(), reason), nullptr) << why.message();
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << why.message();
  EXPECT_EQ(view.width, 4);
  EXPECT_EQ(view.data[0], 99);
  std::remove((dir + "/" + name).c_str());
}

// A Softimage PIC with a short RLE packet (stb 2.27: NULL read, SIGSEGV) and a 50-byte
// Radiance HDR with a short RLE scanline (stb 2.27: endless loop), both named .png in a
// directory; GIF and PSD (truncated ones leave uninitialised rows). None reaches stb.
TEST(ImageFormat, FormatsWeDoNotSupportAreRefusedByTheirFirstBytes) {
  const std::string dir = test::ScratchDir("formats");
  Bytes pic = {0x53, 0x80, 0xF6, 0x34};
  pic.resize(88, 0);
  Append(&pic, "PICT");
  Be16(&pic, 4);
  Be16(&pic, 4);
  pic.insert(pic.end(), {0x3F, 0x80, 0, 0, 0, 3, 0, 0, 0, 8, 2, 0xE0, 0x80});
  ExpectRefusedThenGoodFrame(dir, "frame.png", pic, "not a PNG, JPEG, PGM/PPM, BMP or TGA");
  Bytes hdr;
  Append(&hdr, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 8\n");
  hdr.insert(hdr.end(), {2, 2, 0, 8, 0x85});
  ExpectRefusedThenGoodFrame(dir, "frame.png", hdr, "not a PNG, JPEG, PGM/PPM, BMP or TGA");
  Bytes gif;
  Append(&gif, "GIF89a");
  Le16(&gif, 64);
  Le16(&gif, 64);
  gif.insert(gif.end(), {0, 0, 0});
  ExpectRefusedThenGoodFrame(dir, "frame.png", gif, "not a PNG");
  Bytes psd;
  Append(&psd, "8BPS");
  psd.resize(26, 0);
  ExpectRefusedThenGoodFrame(dir, "frame.tga", psd, "not a PNG");
  Bytes text;
  Append(&text, "this is not an image at all\n");
  ExpectRefusedThenGoodFrame(dir, "notes.jpg", text, "not a PNG");
}

// A PGM header claiming 1920x1080 over 100 bytes, a truncated PPM, a 30-byte TGA, a TGA
// whose RLE packets stop early, a BMP missing half its rows, a JPEG with no scan: stb
// 2.27 "decodes" each (the PGM, the TGA and the JPEG came back as uninitialised heap
// under glibc's M_PERTURB). Each is skipped naming what is missing.
TEST(ImageFormat, FilesShorterThanTheirHeaderAreSkippedNotUninitialisedPixels) {
  const std::string dir = test::ScratchDir("short");
  Bytes pgm;
  Append(&pgm, "P5\n1920 1080\n255\n");
  pgm.resize(pgm.size() + 100, 7);
  ExpectRefusedThenGoodFrame(dir, "a.pgm", pgm, "truncated PNM");
  Bytes ppm;
  Append(&ppm, "P6\n# comment\n4 4\n255\n");
  ppm.resize(ppm.size() + 4 * 4 * 3 - 1, 7);
  ExpectRefusedThenGoodFrame(dir, "a.ppm", ppm, "truncated PNM");
  Bytes pgm16;
  Append(&pgm16, "P5 4 4 65535 ");
  pgm16.resize(pgm16.size() + 4 * 4 * 2 - 2, 7);  // 16-bit: two bytes per pixel
  ExpectRefusedThenGoodFrame(dir, "a16.pgm", pgm16, "truncated PNM");
  ExpectRefusedThenGoodFrame(dir, "a.tga", TgaGray(64, 64, 12, 5), "truncated TGA");
  Bytes rle = TgaGray(8, 8, 0, 0);
  rle[2] = 11;                                       // RLE gray
  rle.insert(rle.end(), {0x80 | 31, 9, 0x80 | 15});  // 32 + 16 of 64 pixels, then a count alone
  ExpectRefusedThenGoodFrame(dir, "b.tga", rle, "truncated TGA");
  ExpectRefusedThenGoodFrame(dir, "a.bmp", Bmp24(16, 16, 8, 3), "truncated BMP");
  Bytes bmp_offset = Bmp24(4, 4, 4, 3);
  bmp_offset[10] = 20;  // the pixel data "starts" inside the header
  ExpectRefusedThenGoodFrame(dir, "b.bmp", bmp_offset, "offset inside the header");
  ExpectRefusedThenGoodFrame(dir, "a.jpg", JpegWithoutScan(), "has no scan");
}

// The gate is exact, not just strict: files of exactly the length their header implies
// decode to their pixels (an RLE TGA, a raw TGA, a BMP, a 16-bit PGM, a PNM ending in a
// comment-free single blank).
TEST(ImageFormat, FilesOfExactlyTheImpliedLengthDecode) {
  const std::string dir = test::ScratchDir("exact");
  Bytes rle = TgaGray(8, 8, 0, 0);
  rle[2] = 11;
  rle.insert(rle.end(), {0x80 | 31, 40, 0x80 | 31, 40});  // two runs of 32 pixels
  Bytes pgm16;
  Append(&pgm16, "P5 2 2 65535 ");
  for (int i = 0; i < 4; ++i) pgm16.insert(pgm16.end(), {40, 40});  // 0x2828 in either byte order
  const std::pair<const char*, Bytes> files[] = {{"a.tga", rle},
                                                 {"b.tga", TgaGray(8, 8, 64, 40)},
                                                 {"c.bmp", Bmp24(5, 3, 3, 40)},
                                                 {"d.pgm", pgm16},
                                                 {"e.pgm", Pgm(3, 3, 40)}};
  for (const auto& [name, bytes] : files) test::WriteBytes(dir + "/" + name, bytes);
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  for (const auto& [name, bytes] : files) {
    GrayView view;
    Status why;
    ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << name << ": " << why.message();
    for (int y = 0; y < view.height; ++y)
      for (int x = 0; x < view.width; ++x)
        ASSERT_EQ(view.data[y * view.stride_bytes + x], 40) << name << " at " << x << "," << y;
  }
}

}  // namespace
}  // namespace myoface::platform
