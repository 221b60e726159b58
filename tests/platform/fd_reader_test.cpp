// The stoppable reads of stdin and FIFOs (platform/input/src/fd_reader.h), alone and under
// the Y4M source and the landmark CSV: a stop asked for from another thread, or through a
// watched signal flag, ends a read that waits for a writer that stalls; an EINTR does not
// end it; a writer that delivers a frame in small pieces with pauses still gives the exact
// frame. The timeouts below are guards against a hang, never the assertion.
#include "fd_reader.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.h"
#include "myoface/platform/input/landmark_csv.h"
#include "myoface/platform/input/landmark_pts.h"
#include "myoface/platform/input/y4m_source.h"
#include "test_files.h"

namespace myoface::platform {
namespace {

// Far beyond any poll period: only a read that never ends reaches it.
constexpr auto kHangGuard = std::chrono::seconds(30);

// A few poll periods, so the reader is (very likely) inside poll() when the stop comes.
void LetTheReaderWait() { std::this_thread::sleep_for(std::chrono::milliseconds(3 * kStopPollMs)); }

void WriteAll(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    ASSERT_GT(w, 0) << std::strerror(errno);
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

// Writes `bytes` in pieces of `piece` bytes with a pause after each.
void WriteInPieces(int fd, const std::string& bytes, std::size_t piece) {
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    WriteAll(fd, bytes.data() + at, std::min(piece, bytes.size() - at));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// A gray Y4M frame (Cmono) whose bytes say where they are.
std::string MonoFrame(int w, int h, int seed) {
  std::string f = "FRAME\n";
  for (int i = 0; i < w * h; ++i) f.push_back(static_cast<char>((i * 7 + seed * 13) & 0xff));
  return f;
}

std::string MonoHeader(int w, int h) {
  return "YUV4MPEG2 W" + std::to_string(w) + " H" + std::to_string(h) + " F30:1 Ip A1:1 Cmono\n";
}

// A FIFO in a scratch directory, and its writer end, opened once the reader has opened.
class Fifo {
 public:
  explicit Fifo(const char* name) {
    path_ = test::ScratchDir(name) + "/in.fifo";
    ::unlink(path_.c_str());
    EXPECT_EQ(::mkfifo(path_.c_str(), 0600), 0) << std::strerror(errno);
  }
  ~Fifo() {
    CloseWriter();
    ::unlink(path_.c_str());
  }
  const std::string& path() const { return path_; }
  // O_RDWR never blocks on a FIFO (Linux): the writer exists before or after the reader,
  // and the bytes wait in the pipe until read. Holding it open is a writer that stalls.
  int OpenWriter() {
    if (fd_ < 0) fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
    return fd_;
  }
  void CloseWriter() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

// ------------------------------------------------------------------------ FdReader

TEST(FdReader, RequestStopFromAnotherThreadEndsAReadWaitingInPoll) {
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  FdReader reader;
  ASSERT_EQ(reader.Open(p[0], /*owns=*/true), 0);
  EXPECT_FALSE(reader.regular());
  WriteAll(p[1], "frame,x0", 8);  // a line begun, then the writer stalls
  auto line = std::async(std::launch::async, [&] {
    char buf[64];
    std::size_t len = 0;
    const ReadStatus r = reader.ReadLine(buf, sizeof buf, &len);
    return std::make_pair(r, std::string(buf, len));
  });
  LetTheReaderWait();
  EXPECT_EQ(line.wait_for(std::chrono::seconds(0)), std::future_status::timeout)
      << "the read waits while the writer stalls";
  reader.RequestStop();
  ASSERT_EQ(line.wait_for(kHangGuard), std::future_status::ready) << "the stop ended the wait";
  const auto got = line.get();
  EXPECT_EQ(got.first, ReadStatus::kInterrupted);
  EXPECT_EQ(got.second, "frame,x0");
  // Stopped for good: the next wait ends at once, even with bytes to come.
  WriteAll(p[1], "\n", 1);
  char buf[8];
  std::size_t len = 0;
  EXPECT_EQ(reader.ReadLine(buf, sizeof buf, &len), ReadStatus::kInterrupted);
  ::close(p[1]);
}

TEST(FdReader, AWatchedSignalFlagSetElsewhereEndsTheWait) {
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  FdReader reader;
  ASSERT_EQ(reader.Open(p[0], /*owns=*/true), 0);
  static volatile std::sig_atomic_t flag = 0;
  flag = 0;
  reader.WatchStopFlag(&flag);
  auto read = std::async(std::launch::async, [&] {
    uint8_t frame[100];
    std::size_t got = 0;
    return reader.ReadExact(frame, sizeof frame, &got);
  });
  LetTheReaderWait();
  flag = SIGTERM;  // as a handler running on another thread sets it: no EINTR here
  ASSERT_EQ(read.wait_for(kHangGuard), std::future_status::ready);
  EXPECT_EQ(read.get(), ReadStatus::kInterrupted);
  reader.WatchStopFlag(nullptr);
  ::close(p[1]);
}

extern "C" void IgnoreTheSignal(int) {}

TEST(FdReader, AnEintrDoesNotEndTheReadOnlyAStopDoes) {
  struct sigaction sa {
  }, old{};
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: poll and read return EINTR
  sa.sa_handler = IgnoreTheSignal;
  ASSERT_EQ(sigaction(SIGUSR2, &sa, &old), 0);
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  FdReader reader;
  ASSERT_EQ(reader.Open(p[0], /*owns=*/true), 0);
  std::promise<pthread_t> who;
  auto read = std::async(std::launch::async, [&] {
    who.set_value(pthread_self());
    uint8_t frame[5000];
    std::size_t got = 0;
    const ReadStatus r = reader.ReadExact(frame, sizeof frame, &got);
    return std::make_pair(r, got);
  });
  const pthread_t reader_thread = who.get_future().get();
  for (int i = 0; i < 5; ++i) {
    LetTheReaderWait();
    pthread_kill(reader_thread, SIGUSR2);
  }
  EXPECT_EQ(read.wait_for(std::chrono::milliseconds(2 * kStopPollMs)), std::future_status::timeout)
      << "an EINTR alone ends nothing";
  const std::string bytes(5000, 'y');
  WriteInPieces(p[1], bytes, 1000);
  ASSERT_EQ(read.wait_for(kHangGuard), std::future_status::ready);
  const auto got = read.get();
  EXPECT_EQ(got.first, ReadStatus::kOk);
  EXPECT_EQ(got.second, 5000u);
  ::close(p[1]);
  sigaction(SIGUSR2, &old, nullptr);
}

TEST(FdReader, LinesLikeFgetsEndsAndRegularFilesSeek) {
  const std::string dir = test::ScratchDir("fd_reader");
  test::WriteText(dir + "/lines.txt", "one\ntwo is longer\nlast");
  const int fd = ::open((dir + "/lines.txt").c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  FdReader reader;
  ASSERT_EQ(reader.Open(fd, /*owns=*/true, /*buffer_bytes=*/5), 0);  // refills mid-line
  EXPECT_TRUE(reader.regular());
  char buf[8];
  std::size_t len = 0;
  ASSERT_EQ(reader.ReadLine(buf, sizeof buf, &len), ReadStatus::kOk);
  EXPECT_EQ(std::string(buf, len), "one\n");
  EXPECT_EQ(reader.Tell(), 4);
  ASSERT_EQ(reader.ReadLine(buf, sizeof buf, &len), ReadStatus::kOk);
  EXPECT_EQ(std::string(buf), "two is ") << "cut at cap - 1, no newline: too long";
  ASSERT_EQ(reader.SkipLine(), ReadStatus::kOk);
  ASSERT_EQ(reader.ReadLine(buf, sizeof buf, &len), ReadStatus::kOk);
  EXPECT_EQ(std::string(buf, len), "last") << "unterminated at the end";
  EXPECT_EQ(reader.ReadLine(buf, sizeof buf, &len), ReadStatus::kEnd);
  EXPECT_EQ(len, 0u);
  ASSERT_TRUE(reader.Seek(4));
  uint8_t three[3];
  std::size_t got = 0;
  ASSERT_EQ(reader.ReadExact(three, 3, &got), ReadStatus::kOk);
  EXPECT_EQ(std::memcmp(three, "two", 3), 0);
  uint8_t rest[64];
  EXPECT_EQ(reader.ReadExact(rest, sizeof rest, &got), ReadStatus::kEnd);
  EXPECT_EQ(got, std::strlen(" is longer\nlast"));
}

// ------------------------------------------------------------------ Y4M on a FIFO

// A frame larger than the reader's buffer (read straight into the frame) and a small one
// (through the buffer), each written in small pieces with pauses, the header and the
// FRAME line split too: the exact bytes, and no allocation per frame.
TEST(Y4mFifo, AFrameWrittenInSmallPiecesWithPausesIsExact) {
  for (const int w : {320, 40}) {
    const int h = w * 3 / 4;
    Fifo fifo("y4m_pieces");
    Y4mSource source(fifo.path());
    EXPECT_TRUE(source.live()) << "a FIFO cannot be read twice";
    const std::string f0 = MonoFrame(w, h, 0), f1 = MonoFrame(w, h, 1);
    std::thread writer([&] {
      const int fd = fifo.OpenWriter();
      const std::string header = MonoHeader(w, h);
      WriteInPieces(fd, header, 7);
      WriteInPieces(fd, f0.substr(0, 3), 3);
      WriteInPieces(fd, f0.substr(3), 997);
      WriteInPieces(fd, f1, 1500);
      fifo.CloseWriter();  // the end of the stream
    });
    ASSERT_TRUE(source.Open().ok());
    GrayView view;
    Status why;
    ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame) << why.message();
    EXPECT_EQ(view.width, w);
    EXPECT_EQ(view.frame, 0u);
    EXPECT_EQ(std::memcmp(view.data, f0.data() + 6, static_cast<std::size_t>(w * h)), 0);
    FrameResult r;
    {
      test::AllocCounter counter;
      r = source.Next(&view, &why);
      EXPECT_EQ(counter.count(), 0u) << "a frame from a pipe allocates nothing";
    }
    ASSERT_EQ(r, FrameResult::kFrame) << why.message();
    EXPECT_EQ(view.frame, 1u);
    EXPECT_EQ(std::memcmp(view.data, f1.data() + 6, static_cast<std::size_t>(w * h)), 0);
    EXPECT_EQ(source.Next(&view, &why), FrameResult::kEnd);
    writer.join();
  }
}

TEST(Y4mFifo, ATruncatedFrameFromAPipeIsSkippedNamingItThenEnds) {
  Fifo fifo("y4m_truncated");
  Y4mSource source(fifo.path());
  const int fd = fifo.OpenWriter();
  const std::string frame = MonoFrame(16, 8, 0);
  const std::string bytes = MonoHeader(16, 8) + frame + frame.substr(0, 50);
  WriteAll(fd, bytes.data(), bytes.size());
  ASSERT_TRUE(source.Open().ok());
  fifo.CloseWriter();
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kSkipped);
  EXPECT_NE(std::strstr(why.message(), "frame 1 is truncated (44 of 128 bytes)"), nullptr)
      << why.message();
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kEnd);
}

// A writer that stalls after one frame: the next Next() waits until RequestStop() comes
// from another thread, then ends the input quietly (kEnd, no message).
TEST(Y4mFifo, RequestStopEndsANextWaitingForAWriterThatStalls) {
  Fifo fifo("y4m_stall");
  Y4mSource source(fifo.path());
  const int fd = fifo.OpenWriter();
  const std::string bytes = MonoHeader(16, 8) + MonoFrame(16, 8, 0);
  WriteAll(fd, bytes.data(), bytes.size());
  ASSERT_TRUE(source.Open().ok());
  GrayView view;
  Status why;
  ASSERT_EQ(source.Next(&view, &why), FrameResult::kFrame);
  auto next = std::async(std::launch::async, [&] {
    Status w;
    const FrameResult r = source.Next(&view, &w);
    return std::make_pair(r, std::string(w.ok() ? "" : w.message()));
  });
  LetTheReaderWait();
  source.RequestStop();
  ASSERT_EQ(next.wait_for(kHangGuard), std::future_status::ready);
  const auto got = next.get();
  EXPECT_EQ(got.first, FrameResult::kEnd);
  EXPECT_EQ(got.second, "") << "a stop is not an input error";
  EXPECT_EQ(source.Next(&view, &why), FrameResult::kEnd);
}

// Open() waits for the header of a FIFO whose writer has not written: a stop (here the
// watched flag) ends it with an error instead of holding the run's start-up.
TEST(Y4mFifo, AStopEndsAnOpenWaitingForTheHeader) {
  Fifo fifo("y4m_no_header");
  fifo.OpenWriter();
  Y4mSource source(fifo.path());
  static volatile std::sig_atomic_t flag = 0;
  flag = 0;
  source.WatchStopFlag(&flag);
  auto open = std::async(std::launch::async, [&] { return source.Open().ok(); });
  LetTheReaderWait();
  flag = SIGINT;
  ASSERT_EQ(open.wait_for(kHangGuard), std::future_status::ready);
  EXPECT_FALSE(open.get());
  source.WatchStopFlag(nullptr);
}

// ---------------------------------------------------------- landmark CSV on a FIFO

TEST(LandmarkCsvFifo, RowsComeInPiecesAndAStopEndsTheWaitForTheNext) {
  Fifo fifo("csv_stall");
  LandmarkCsvSource csv(fifo.path());
  std::thread writer([&] {
    const int fd = fifo.OpenWriter();
    WriteInPieces(fd, "frame,x0,y0\n0,1.5,2", 4);
    WriteInPieces(fd, ".25\n", 1);
    // ... and then the tracker stalls, its end held open.
  });
  ASSERT_TRUE(csv.Open().ok());
  Landmarks lm;
  Status why;
  ASSERT_EQ(csv.Next(&lm, &why), FrameResult::kFrame) << why.message();
  EXPECT_FLOAT_EQ(lm.x_px[0], 1.5f);
  EXPECT_FLOAT_EQ(lm.y_px[0], 2.25f);
  writer.join();
  auto next = std::async(std::launch::async, [&] {
    Landmarks more;
    Status w;
    return csv.Next(&more, &w);
  });
  LetTheReaderWait();
  csv.RequestStop();
  ASSERT_EQ(next.wait_for(kHangGuard), std::future_status::ready);
  EXPECT_EQ(next.get(), FrameResult::kEnd);
}

TEST(LandmarkFiles, APtsPathNamingAFifoIsRefusedWithoutWaiting) {
  Fifo fifo("pts_fifo");  // no writer: a blocking open would wait for ever
  auto read = std::async(std::launch::async, [&] {
    Landmarks lm;
    return ReadPts(fifo.path().c_str(), &lm);
  });
  ASSERT_EQ(read.wait_for(kHangGuard), std::future_status::ready);
  const Status st = read.get();
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "not a regular file"), nullptr) << st.message();
}

}  // namespace
}  // namespace myoface::platform
