// Still-image source: decoded pixels against hand-written PGM/PPM bytes (and the same
// pixels re-encoded as PNG/BMP/TGA by ffmpeg), directory/glob ordering, bad inputs.
#include <gtest/gtest.h>

#include <cstring>

#include "alloc_counter.h"
#include "myoface/platform/input/image_source.h"
#include "test_files.h"

namespace myoface::platform {
namespace {

// A 5x3 binary PGM whose pixels are 10*i + marker.
std::vector<uint8_t> Pgm(int width, int height, uint8_t marker) {
  const std::string head =
      "P5\n" + std::to_string(width) + " " + std::to_string(height) + "\n255\n";
  std::vector<uint8_t> bytes(head.begin(), head.end());
  for (int i = 0; i < width * height; ++i)
    bytes.push_back(static_cast<uint8_t>((10 * i + marker) & 0xff));
  return bytes;
}

// Next() skips the next file: its name and (when given) the reason are in the message.
void ExpectSkipped(ImageSource* source, GrayView* view, Status* why, const char* name,
                   const char* reason) {
  EXPECT_EQ(source->Next(view, why), FrameResult::kSkipped) << name;
  EXPECT_NE(std::strstr(why->message(), name), nullptr) << why->message();
  if (reason != nullptr) {
    EXPECT_NE(std::strstr(why->message(), reason), nullptr) << why->message();
  }
}

std::string CorpusFile(const char* name) {
  return std::string(MYOFACE_SOURCE_DIR) + "/tests/fuzz/corpus/image_source/" + name;
}

// A directory of `bad` (written as `bad_name`, sorted first) and a good 4x4 PGM of value
// `marker`: the bad file is skipped with a message naming it and `reason`, and the
// sequence goes on with the good one.
void ExpectSkippedThenGoodFrame(const char* scratch, const char* bad_name,
                                const std::vector<uint8_t>& bad, const char* reason,
                                uint8_t marker) {
  const std::string dir = test::ScratchDir(scratch);
  test::WriteBytes(dir + "/" + bad_name, bad);
  test::WriteBytes(dir + "/b_good.pgm", Pgm(4, 4, marker));
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ExpectSkipped(&source, &view, &why, bad_name, reason);
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(view.data[0], marker);
}

TEST(ImageSource, PgmPixelsAreExact) {
  const std::string dir = test::ScratchDir("pgm");
  test::WriteBytes(dir + "/a.pgm", Pgm(5, 3, 7));
  ImageSource source(dir + "/a.pgm");
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << why.message();
  ASSERT_EQ(view.width, 5);
  ASSERT_EQ(view.height, 3);
  for (int i = 0; i < 15; ++i) {
    EXPECT_EQ(view.data[(i / 5) * view.stride_bytes + i % 5], 10 * i + 7) << i;
  }
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kEnd);
}

TEST(ImageSource, PpmIsConvertedWithDocumentedLumaWeights) {
  const std::string dir = test::ScratchDir("ppm");
  // Two pixels: pure red 200 and (10, 100, 250). Gray = (77 R + 150 G + 29 B) >> 8.
  std::string head = "P6\n2 1\n255\n";
  std::vector<uint8_t> bytes(head.begin(), head.end());
  for (uint8_t v : {200, 0, 0, 10, 100, 250}) bytes.push_back(v);
  test::WriteBytes(dir + "/c.ppm", bytes);
  ImageSource source(dir + "/c.ppm");
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << why.message();
  EXPECT_EQ(view.data[0], (77 * 200) >> 8);                        // 60
  EXPECT_EQ(view.data[1], (77 * 10 + 150 * 100 + 29 * 250) >> 8);  // 89
}

TEST(ImageSource, PngBmpTgaFromFfmpegDecodeToTheSamePixels) {
  if (!test::HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not found at configure time";
  const std::string dir = test::ScratchDir("formats");
  test::WriteBytes(dir + "/src.pgm", Pgm(16, 8, 3));
  // Gray PNG is lossless; BMP/TGA as 24-bit with R = G = B, whose luma is exact because
  // the weights sum to 256.
  ASSERT_TRUE(test::Ffmpeg("-i " + dir + "/src.pgm " + dir + "/x.png"));
  ASSERT_TRUE(test::Ffmpeg("-i " + dir + "/src.pgm -pix_fmt bgr24 " + dir + "/x.bmp"));
  ASSERT_TRUE(test::Ffmpeg("-i " + dir + "/src.pgm -pix_fmt bgr24 " + dir + "/x.tga"));
  const std::vector<uint8_t> pgm = Pgm(16, 8, 3);
  const uint8_t* expected = pgm.data() + pgm.size() - 16 * 8;
  for (const char* name : {"x.png", "x.bmp", "x.tga"}) {
    ImageSource source(dir + "/" + name);
    ASSERT_TRUE(source.Open().ok()) << name;
    GrayView view;
    Status why;
    ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << name << ": " << why.message();
    ASSERT_EQ(view.width, 16);
    ASSERT_EQ(view.height, 8);
    for (int y = 0; y < 8; ++y) {
      EXPECT_EQ(0, std::memcmp(view.data + y * view.stride_bytes, expected + y * 16, 16))
          << name << " row " << y;
    }
  }
}

TEST(ImageSource, DirectoryIsSortedAndIgnoresOtherFiles) {
  const std::string dir = test::ScratchDir("dir");
  test::WriteBytes(dir + "/b.pgm", Pgm(4, 2, 2));
  test::WriteBytes(dir + "/a.pgm", Pgm(4, 2, 1));
  test::WriteBytes(dir + "/c.PGM", Pgm(4, 2, 3));
  test::WriteText(dir + "/notes.txt", "not an image");
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  ASSERT_EQ(source.files().size(), 3u);
  GrayView view;
  Status why;
  for (int marker = 1; marker <= 3; ++marker) {
    ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << why.message();
    EXPECT_EQ(view.data[0], marker);
    EXPECT_EQ(view.frame, static_cast<uint64_t>(marker - 1));
  }
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kEnd);
}

// Skip() (the detect-ahead stage's reader) numbers frames exactly as Next() does, a bad
// file included, without reading the files it passes.
TEST(ImageSource, SkipNumbersFramesAsNextDoesWithoutReadingThem) {
  const std::string dir = test::ScratchDir("skip");
  test::WriteBytes(dir + "/a.pgm", Pgm(4, 2, 1));
  test::WriteText(dir + "/b.pgm", "not a PGM");
  test::WriteBytes(dir + "/c.pgm", Pgm(4, 2, 3));
  test::WriteBytes(dir + "/d.pgm", Pgm(4, 2, 4));
  ImageSource source(dir);
  uint64_t frame = 99;
  Status why;
  EXPECT_EQ(source.Skip(&frame, &why), FrameResult::kFatal) << "not open";
  ASSERT_TRUE(source.Open().ok());
  // Make a.pgm and c.pgm unreadable after Open(): skipping them must not notice.
  std::remove((dir + "/a.pgm").c_str());
  std::remove((dir + "/c.pgm").c_str());
  ASSERT_EQ(source.Skip(&frame, &why), FrameResult::kFrame);
  EXPECT_EQ(frame, 0u);
  ASSERT_EQ(source.Skip(&frame, &why), FrameResult::kFrame) << "the bad file uses up a number";
  EXPECT_EQ(frame, 1u);
  ASSERT_EQ(source.Skip(&frame, &why), FrameResult::kFrame);
  EXPECT_EQ(frame, 2u);
  GrayView view;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << why.message();
  EXPECT_EQ(view.frame, 3u);
  EXPECT_EQ(view.data[0], 4);
  EXPECT_EQ(source.Skip(&frame, &why), FrameResult::kEnd);
}

TEST(ImageSource, GlobPattern) {
  const std::string dir = test::ScratchDir("glob");
  test::WriteBytes(dir + "/shot_2.pgm", Pgm(4, 2, 20));
  test::WriteBytes(dir + "/shot_1.pgm", Pgm(4, 2, 10));
  test::WriteBytes(dir + "/other.pgm", Pgm(4, 2, 99));
  ImageSource source(dir + "/shot_*.pgm");
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(view.data[0], 10);
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(view.data[0], 20);
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kEnd);
  ImageSource none(dir + "/nothing_*.png");
  const Status st = none.Open();
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(std::strstr(st.message(), "nothing_*.png"), nullptr);
}

TEST(ImageSource, OversizedImageIsSkippedNamingTheFileAndSequenceGoesOn) {
  const std::string dir = test::ScratchDir("big");
  test::WriteBytes(dir + "/1.pgm", Pgm(8, 8, 1));
  test::WriteBytes(dir + "/2.pgm", Pgm(40, 8, 2));
  test::WriteBytes(dir + "/3.pgm", Pgm(8, 8, 3));
  ImageSourceOptions options;
  options.max_width = 32;
  options.max_height = 32;
  ImageSource source(dir, options);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kSkipped);
  EXPECT_EQ(why.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(why.message(), "2.pgm"), nullptr) << why.message();
  EXPECT_NE(std::strstr(why.message(), "40x8"), nullptr) << why.message();
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(view.data[0], 3);
}

TEST(ImageSource, CorruptPngIsSkippedNamingTheFile) {
  const std::string dir = test::ScratchDir("corrupt");
  std::vector<uint8_t> png;
  if (test::FileExists(test::AstronautPath())) {
    png = test::ReadBytes(test::AstronautPath());
    png.resize(2000);  // valid signature and header, truncated image data
  } else {
    const char sig[] = "\x89PNG\r\n\x1a\ngarbage";
    png.assign(sig, sig + sizeof sig - 1);
  }
  test::WriteBytes(dir + "/a_cut.png", png);
  test::WriteText(dir + "/b_text.png", "this is not a PNG at all");
  test::WriteBytes(dir + "/c_good.pgm", Pgm(4, 4, 5));
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ExpectSkipped(&source, &view, &why, "a_cut.png", nullptr);
  ExpectSkipped(&source, &view, &why, "b_text.png", nullptr);
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(view.data[0], 5);
}

// Debian's stb_image 2.27 overflows a heap buffer on a DHT segment declaring more than 256
// codes (found by fuzz_image_source); ImageSource must reject such a JPEG before decoding.
TEST(ImageSource, JpegWithOversizedHuffmanTableIsSkippedBeforeDecoding) {
  std::vector<uint8_t> jpg = {0xFF, 0xD8,                          // SOI
                              0xFF, 0xE0, 0x00, 0x04, 0x4A, 0x46,  // APP0 (skipped)
                              0xFF, 0xC4};                         // DHT
  const int n_codes = 16 * 17;                                     // 272 > 256
  const int length = 2 + 1 + 16 + n_codes;
  jpg.push_back(static_cast<uint8_t>(length >> 8));
  jpg.push_back(static_cast<uint8_t>(length & 0xFF));
  jpg.push_back(0x00);                             // class 0, id 0
  for (int i = 0; i < 16; ++i) jpg.push_back(17);  // 16 x 17 codes
  for (int i = 0; i < n_codes; ++i) jpg.push_back(static_cast<uint8_t>(i));
  jpg.push_back(0xFF);
  jpg.push_back(0xD9);  // EOI
  ExpectSkippedThenGoodFrame("dht", "a_bad_dht.jpg", jpg, "Huffman", 9);
}

// The same overflow is reachable through stbi_info(), which parses the DHT segments in
// front of the frame header: this file (found by fuzz_image_source after the check above
// was added) has a valid first table and an oversized second one in the same segment,
// before SOF0. The check must run before any stb call, so the message names the table.
TEST(ImageSource, JpegWithOversizedHuffmanTableBeforeTheFrameHeaderIsSkipped) {
  ExpectSkippedThenGoodFrame("dht_before_sof", "a_bad_dht.jpg",
                             test::ReadBytes(CorpusFile("regression_dht_before_sof.jpg")),
                             "Huffman", 8);
}

// stb_image 2.27 mallocs its JPEG decoder state without clearing it: a scan that selects a
// Huffman table no DHT segment defined decodes with garbage tables and reads far outside
// them (UBSan in stbi__jpeg_huff_decode; found by fuzz_image_source after ~340 000 runs).
// The check must reject the file before stb sees it; real baseline JPEGs still decode.
TEST(ImageSource, JpegScanWithAnUndefinedHuffmanTableIsSkipped) {
  const std::string dir = test::ScratchDir("undefined_dht");
  test::WriteBytes(dir + "/a_undefined_table.jpg",
                   test::ReadBytes(CorpusFile("regression_jpeg_scan_undefined_huffman_table.jpg")));
  test::WriteBytes(dir + "/b_real.jpg", test::ReadBytes(CorpusFile("color_32x32.jpg")));
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ExpectSkipped(&source, &view, &why, "a_undefined_table.jpg", "no DHT defined");
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << why.message();
  EXPECT_EQ(view.width, 32);
}

// Debian's stb_image 2.27 "decodes" a PGM whose height field is not a number as a 1x0
// image (found by fuzz_image_source); ImageSource must skip it, not deliver an empty frame.
TEST(ImageSource, PgmWithZeroHeightIsSkippedNotAnEmptyFrame) {
  const std::string dir = test::ScratchDir("zero_height");
  const std::string head = "P5\n1\x96\x96\xe2";  // width 1, then no digits for the height
  std::vector<uint8_t> bad(head.begin(), head.end());
  bad.resize(84, 0x69);
  test::WriteBytes(dir + "/a_zero_height.pgm", bad);
  test::WriteText(dir + "/b_zero_width.pgm", "P5\n0 4\n255\nabcd");
  test::WriteBytes(dir + "/c_good.pgm", Pgm(4, 4, 6));
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ExpectSkipped(&source, &view, &why, "a_zero_height.pgm", nullptr);
  ExpectSkipped(&source, &view, &why, "b_zero_width.pgm", nullptr);
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(view.width, 4);
  EXPECT_EQ(view.data[0], 6);
}

// stb_image 2.27 grows its IDAT buffer to whatever a chunk header claims before reading
// it (found by fuzz_image_source: a 300-byte PNG made it allocate 1.5 GB). A chunk longer
// than the rest of the file is rejected before stb sees the file.
TEST(ImageSource, PngChunkLongerThanTheFileIsSkippedBeforeDecoding) {
  ExpectSkippedThenGoodFrame("png_chunk", "a_huge_idat.png",
                             test::ReadBytes(CorpusFile("regression_png_huge_idat.png")), "chunk",
                             4);
}

// stb_image 2.27 parses PNM header numbers into an int without a bound (signed overflow,
// found by fuzz_image_source under UBSan); such a header is rejected before stb reads it.
TEST(ImageSource, PnmHeaderNumberOverflowingAnIntAnd16BitPpmAreSkipped) {
  const std::string dir = test::ScratchDir("pnm_overflow");
  test::WriteText(dir + "/a_width.pgm", "P5\n1 12000000000000000000000000000\n255\nx");
  test::WriteText(dir + "/b_maxval.pgm", "P5\n# a comment\n1 1\n99999999999\nx");
  // stb 2.27 converts a 16-bit PPM to gray with its 8-bit routine and then reads the
  // result as 16-bit (heap read overflow under ASan): refused as well.
  std::string ppm16 = "P6\n2 1\n65535\n";
  ppm16.append(12, '\x40');
  test::WriteText(dir + "/c_16bit.ppm", ppm16);
  test::WriteBytes(dir + "/d_good.pgm", Pgm(4, 4, 3));
  ImageSource source(dir);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  for (const char* name : {"a_width.pgm", "b_maxval.pgm"}) {
    EXPECT_EQ(source.Next(&view, &why), FrameResult::kSkipped) << name;
    EXPECT_NE(std::strstr(why.message(), name), nullptr) << why.message();
    EXPECT_NE(std::strstr(why.message(), "2147483647"), nullptr) << why.message();
  }
  ExpectSkipped(&source, &view, &why, "c_16bit.ppm", "16-bit PPM");
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(view.data[0], 3);
}

TEST(ImageSource, MissingFileFailsAtOpen) {
  ImageSource source("/nonexistent/face.png");
  const Status st = source.Open();
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(std::strstr(st.message(), "/nonexistent/face.png"), nullptr);
}

// stb_image allocates while decoding; this measures it (documented in docs/platform.md)
// and checks that it is bounded per image rather than growing.
TEST(ImageSource, DecodeAllocationsAreBoundedPerImage) {
  if (!test::FileExists(test::AstronautPath())) GTEST_SKIP() << "astronaut.png not installed";
  ImageSourceOptions options;
  options.loop = true;
  ImageSource source(test::AstronautPath(), options);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  uint64_t counts[3];
  for (uint64_t& c : counts) {
    test::AllocCounter counter;
    ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
    c = counter.count();
  }
  std::printf("[ info ] stb_image PNG decode 512x512 RGB: %llu allocations per image\n",
              static_cast<unsigned long long>(counts[0]));
  EXPECT_EQ(counts[0], counts[1]);
  EXPECT_EQ(counts[1], counts[2]);
  if (test::CountsMalloc()) {
    EXPECT_LT(counts[0], 64u);
  }
}

TEST(ImageSource, IsImageFileName) {
  EXPECT_TRUE(IsImageFileName("a/b.JPG"));
  EXPECT_TRUE(IsImageFileName("x.tga"));
  EXPECT_FALSE(IsImageFileName("x.y4m"));
  EXPECT_FALSE(IsImageFileName("png"));
}

}  // namespace
}  // namespace myoface::platform
