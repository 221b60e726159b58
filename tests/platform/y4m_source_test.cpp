// Y4M reader: header parsing on strings, and whole clips made by ffmpeg at test time,
// compared with the Y plane ffmpeg itself writes as raw video.
#include <gtest/gtest.h>

#include <cstring>

#include "alloc_counter.h"
#include "myoface/platform/input/y4m_header.h"
#include "myoface/platform/input/y4m_source.h"
#include "test_files.h"

namespace myoface::platform {
namespace {

Status Parse(const char* line, Y4mHeader* h) {
  return ParseY4mHeader(line, std::strlen(line), "t.y4m", h);
}

TEST(Y4mHeader, ParsesFfmpegHeader) {
  Y4mHeader h;
  ASSERT_TRUE(Parse("YUV4MPEG2 W64 H48 F5:1 Ip A1:1 C420jpeg XYSCSS=420JPEG\n", &h).ok());
  EXPECT_EQ(h.width, 64);
  EXPECT_EQ(h.height, 48);
  EXPECT_EQ(h.fps_num, 5);
  EXPECT_EQ(h.fps_den, 1);
  EXPECT_EQ(h.chroma, Y4mChroma::k420);
  EXPECT_EQ(h.frame_bytes(), 64u * 48u * 3u / 2u);
}

TEST(Y4mHeader, ChromaVariantsAndOddSizes) {
  Y4mHeader h;
  for (const char* tag : {"C420", "C420paldv", "C420mpeg2", "C420jpeg"}) {
    std::string line = std::string("YUV4MPEG2 W63 H47 ") + tag;
    ASSERT_TRUE(Parse(line.c_str(), &h).ok()) << tag;
    // 63x47 luma + two 32x24 chroma planes (rounded up).
    EXPECT_EQ(h.frame_bytes(), 63u * 47u + 2u * 32u * 24u) << tag;
  }
  ASSERT_TRUE(Parse("YUV4MPEG2 W63 H47 Cmono", &h).ok());
  EXPECT_EQ(h.frame_bytes(), 63u * 47u);
  ASSERT_TRUE(Parse("YUV4MPEG2 W63 H47 C422", &h).ok());
  EXPECT_EQ(h.frame_bytes(), 63u * 47u + 2u * 32u * 47u);
  ASSERT_TRUE(Parse("YUV4MPEG2 W63 H47 C444", &h).ok());
  EXPECT_EQ(h.frame_bytes(), 3u * 63u * 47u);
  ASSERT_TRUE(Parse("YUV4MPEG2 W8 H8", &h).ok());  // no C tag: 4:2:0 by the spec
  EXPECT_EQ(h.chroma, Y4mChroma::k420);
}

TEST(Y4mHeader, RejectsBadHeadersNamingTheField) {
  Y4mHeader h;
  Status st = Parse("YUV4MPEG2 W64 H48 It C420", &h);
  EXPECT_EQ(st.code(), StatusCode::kParseError);
  EXPECT_NE(std::strstr(st.message(), "interlaced"), nullptr) << st.message();
  st = Parse("YUV4MPEG2 W64 H48 C420p10", &h);
  EXPECT_NE(std::strstr(st.message(), "C420p10"), nullptr) << st.message();
  st = Parse("YUV4MPEG2 H48", &h);
  EXPECT_NE(std::strstr(st.message(), "width"), nullptr) << st.message();
  st = Parse("YUV4MPEG2 W-3 H48", &h);
  EXPECT_NE(std::strstr(st.message(), "W-3"), nullptr) << st.message();
  st = Parse("YUV4MPEG2 W64 H48 Fx", &h);
  EXPECT_NE(std::strstr(st.message(), "frame rate"), nullptr) << st.message();
  st = Parse("P5 64 48 255", &h);
  EXPECT_NE(std::strstr(st.message(), "not a Y4M"), nullptr) << st.message();
  st = Parse("YUV4MPEG2 W99999 H48", &h);
  EXPECT_EQ(st.code(), StatusCode::kParseError);
}

struct ClipCase {
  const char* pix_fmt;
  int width, height;
};

class Y4mClip : public ::testing::TestWithParam<ClipCase> {};

// The reader's luma must be byte-identical to what ffmpeg itself decodes as gray.
TEST_P(Y4mClip, MatchesFfmpegRawGray) {
  if (!test::HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not found at configure time";
  const ClipCase c = GetParam();
  const std::string dir = test::ScratchDir(c.pix_fmt);
  const std::string clip = dir + "/clip.y4m", raw = dir + "/clip.gray";
  const std::string size = std::to_string(c.width) + "x" + std::to_string(c.height);
  ASSERT_TRUE(test::Ffmpeg("-f lavfi -i testsrc=size=" + size + ":rate=5 -frames:v 7 -pix_fmt " +
                           c.pix_fmt + " " + clip));
  // extractplanes=y gives ffmpeg's own Y plane bytes (a plain -pix_fmt gray conversion
  // would rescale limited-range luma to full range, which the reader does not do).
  const std::string planes = std::string(c.pix_fmt) == "gray" ? "" : "-vf extractplanes=y ";
  ASSERT_TRUE(test::Ffmpeg("-i " + clip + " " + planes + "-f rawvideo -pix_fmt gray " + raw));
  const std::vector<uint8_t> expected = test::ReadBytes(raw);
  const size_t frame_px = static_cast<size_t>(c.width) * c.height;
  ASSERT_EQ(expected.size(), 7 * frame_px);

  Y4mSource source(clip);
  ASSERT_TRUE(source.Open().ok());
  EXPECT_EQ(source.header().width, c.width);
  EXPECT_EQ(source.header().height, c.height);
  GrayView view;
  Status why;
  int frames = 0;
  FrameResult r;
  while ((r = source.Next(&view, &why)) == FrameResult::kFrame) {
    ASSERT_LT(frames, 7);
    ASSERT_EQ(view.width, c.width);
    ASSERT_EQ(view.height, c.height);
    EXPECT_EQ(view.frame, static_cast<uint64_t>(frames));
    EXPECT_DOUBLE_EQ(view.time_s, frames / 5.0);
    for (int y = 0; y < c.height; ++y) {
      ASSERT_EQ(0, std::memcmp(view.data + y * view.stride_bytes,
                               expected.data() + frames * frame_px + y * c.width, c.width))
          << "frame " << frames << " row " << y;
    }
    ++frames;
  }
  EXPECT_EQ(r, FrameResult::kEnd);
  EXPECT_EQ(frames, 7);
}

INSTANTIATE_TEST_SUITE_P(Formats, Y4mClip,
                         ::testing::Values(ClipCase{"yuv420p", 64, 48}, ClipCase{"gray", 64, 48},
                                           ClipCase{"yuv420p", 63, 47}, ClipCase{"yuv422p", 64, 48},
                                           ClipCase{"yuv444p", 32, 24}),
                         [](const auto& info) {
                           return std::string(info.param.pix_fmt) + "_" +
                                  std::to_string(info.param.width) + "x" +
                                  std::to_string(info.param.height);
                         });

class Y4mBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!test::HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not found at configure time";
    dir_ = test::ScratchDir("bad");
    clip_ = dir_ + "/clip.y4m";
    ASSERT_TRUE(test::Ffmpeg("-f lavfi -i testsrc=size=64x48:rate=5 -frames:v 7 -pix_fmt yuv420p " +
                             clip_));
    bytes_ = test::ReadBytes(clip_);
  }
  std::string dir_, clip_;
  std::vector<uint8_t> bytes_;
};

TEST_F(Y4mBadInput, TruncatedLastFrameIsNamedThenEnds) {
  const std::string cut = dir_ + "/cut.y4m";
  test::WriteBytes(cut, std::vector<uint8_t>(bytes_.begin(), bytes_.end() - 1000));
  Y4mSource source(cut);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  for (int i = 0; i < 6; ++i) ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << i;
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kSkipped);
  EXPECT_NE(std::strstr(why.message(), "cut.y4m"), nullptr) << why.message();
  EXPECT_NE(std::strstr(why.message(), "frame 6"), nullptr) << why.message();
  EXPECT_NE(std::strstr(why.message(), "truncated"), nullptr) << why.message();
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kEnd);
}

TEST_F(Y4mBadInput, MissingFrameMarkerIsFatalNamingTheFrame) {
  // Overwrite the third FRAME marker.
  size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const uint8_t* hit = static_cast<const uint8_t*>(
        memmem(bytes_.data() + pos + (i ? 1 : 0), bytes_.size() - pos - 1, "FRAME", 5));
    ASSERT_NE(hit, nullptr);
    pos = static_cast<size_t>(hit - bytes_.data());
  }
  bytes_[pos] = 'X';
  const std::string bad = dir_ + "/desync.y4m";
  test::WriteBytes(bad, bytes_);
  Y4mSource source(bad);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kFatal);
  EXPECT_NE(std::strstr(why.message(), "frame 2"), nullptr) << why.message();
}

TEST_F(Y4mBadInput, OversizedStreamFailsAtOpen) {
  Y4mSourceOptions options;
  options.max_width = 32;
  options.max_height = 32;
  Y4mSource source(clip_, options);
  const Status st = source.Open();
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "64x48"), nullptr) << st.message();
  EXPECT_NE(std::strstr(st.message(), "clip.y4m"), nullptr) << st.message();
}

TEST_F(Y4mBadInput, LoopRewindsAndNextDoesNotAllocate) {
  Y4mSourceOptions options;
  options.loop = true;
  Y4mSource source(clip_, options);
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  std::vector<uint8_t> first(view.data, view.data + 64 * 48);
  test::AllocCounter counter;
  for (int i = 1; i < 7; ++i) ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);  // frame 0 again
  const uint64_t allocations = counter.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(view.frame, 7u);
  EXPECT_EQ(0, std::memcmp(first.data(), view.data, first.size()));
}

TEST(Y4mSourceErrors, MissingFileAndEmptyFile) {
  Y4mSource missing("/nonexistent/clip.y4m");
  Status st = missing.Open();
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(std::strstr(st.message(), "/nonexistent/clip.y4m"), nullptr);
  const std::string dir = test::ScratchDir("empty");
  test::WriteText(dir + "/empty.y4m", "");
  Y4mSource empty(dir + "/empty.y4m");
  st = empty.Open();
  EXPECT_EQ(st.code(), StatusCode::kParseError);
  EXPECT_NE(std::strstr(st.message(), "empty"), nullptr) << st.message();
}

}  // namespace
}  // namespace myoface::platform
