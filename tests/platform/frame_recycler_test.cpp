// FrameRecycler: the buffer life cycle of the camera source, driven by hand and by a
// randomised producer/consumer schedule with a fixed seed, without any camera.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <thread>

#include "alloc_counter.h"
#include "myoface/platform/input/frame_recycler.h"

namespace myoface::platform {
namespace {

using Wait = FrameRecycler::Wait;

TEST(FrameRecycler, NewestFrameWinsOlderOnesAreDroppedAndRequeued) {
  FrameRecycler r;
  ASSERT_TRUE(r.Init(4).ok());
  r.OnCompleted(0, 10, true);
  r.OnCompleted(1, 11, true);
  r.OnCompleted(2, 12, true);
  int slot = -1, requeue[kMaxCameraBuffers], n = 0;
  ASSERT_EQ(r.Acquire(0, &slot, requeue, &n), Wait::kFrame);
  EXPECT_EQ(slot, 2);
  ASSERT_EQ(n, 2);
  EXPECT_EQ(requeue[0], 0);
  EXPECT_EQ(requeue[1], 1);
  EXPECT_EQ(r.dropped(), 2u);
  // Next call gives back the held slot even when nothing new came.
  ASSERT_EQ(r.Acquire(0, &slot, requeue, &n), Wait::kTimeout);
  ASSERT_EQ(n, 1);
  EXPECT_EQ(requeue[0], 2);
  EXPECT_EQ(r.delivered(), 1u);
}

TEST(FrameRecycler, SequenceGapsCountAsDropped) {
  FrameRecycler r;
  ASSERT_TRUE(r.Init(2).ok());
  int slot, requeue[kMaxCameraBuffers], n;
  r.OnCompleted(0, 100, true);
  ASSERT_EQ(r.Acquire(0, &slot, requeue, &n), Wait::kFrame);
  r.OnCompleted(1, 104, true);  // the sensor produced 101..103 with no buffer queued
  ASSERT_EQ(r.Acquire(0, &slot, requeue, &n), Wait::kFrame);
  EXPECT_EQ(r.dropped(), 3u);
}

TEST(FrameRecycler, FailedCompletionsAreRequeuedNotShown) {
  FrameRecycler r;
  ASSERT_TRUE(r.Init(3).ok());
  int slot = -1, requeue[kMaxCameraBuffers], n;
  r.OnCompleted(1, 5, false);
  ASSERT_EQ(r.Acquire(0, &slot, requeue, &n), Wait::kTimeout);
  ASSERT_EQ(n, 1);
  EXPECT_EQ(requeue[0], 1);
  EXPECT_EQ(r.failed(), 1u);
  EXPECT_EQ(r.delivered(), 0u);
}

TEST(FrameRecycler, RemovalWakesTheConsumer) {
  FrameRecycler r;
  ASSERT_TRUE(r.Init(2).ok());
  std::thread unplug([&r] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    r.OnRemoved();
  });
  int slot, requeue[kMaxCameraBuffers], n;
  // Without the wake-up this would wait the full 10 s (and the test would be slow, not flaky).
  EXPECT_EQ(r.Acquire(10000, &slot, requeue, &n), Wait::kRemoved);
  unplug.join();
}

TEST(FrameRecycler, RejectsBadBufferCounts) {
  FrameRecycler r;
  EXPECT_EQ(r.Init(0).code(), StatusCode::kOutOfMemory);
  EXPECT_EQ(r.Init(kMaxCameraBuffers + 1).code(), StatusCode::kOutOfMemory);
}

// Every slot must always be in exactly one place (camera, completed, held) and none may
// be lost or duplicated, whatever the interleaving. The fake camera completes queued slots
// in order; the consumer acquires at random moments; a fixed seed keeps it reproducible.
TEST(FrameRecycler, RandomScheduleConservesSlotsWithoutAllocating) {
  const char* env = std::getenv("MYOFACE_TEST_SEED");
  const unsigned seed = env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : 1234u;
  std::printf("[ seed ] MYOFACE_TEST_SEED=%u\n", seed);
  std::mt19937 rng(seed);
  constexpr int kBuffers = 4;
  FrameRecycler r;
  ASSERT_TRUE(r.Init(kBuffers).ok());
  int camera_queue[64];  // FIFO of slots queued in the fake camera
  int qhead = 0, qlen = 0;
  for (int s = 0; s < kBuffers; ++s) camera_queue[(qhead + qlen++) % 64] = s;
  int held = -1;
  uint32_t sequence = 0;
  uint64_t completed_ok = 0, shown = 0, gaps = 0;
  test::AllocCounter counter;
  for (int step = 0; step < 5000; ++step) {
    if (rng() % 3 != 0 && qlen > 0) {  // camera completes the oldest queued buffer
      const int s = camera_queue[qhead];
      qhead = (qhead + 1) % 64;
      --qlen;
      const bool ok = rng() % 10 != 0;
      if (rng() % 7 == 0) {
        ++sequence;  // a skipped sensor frame
        ++gaps;
      }
      r.OnCompleted(s, sequence++, ok);
      completed_ok += ok ? 1 : 0;
    } else {
      int slot = -1, requeue[kMaxCameraBuffers], n = 0;
      const Wait w = r.Acquire(0, &slot, requeue, &n);
      for (int i = 0; i < n; ++i) {
        ASSERT_GE(requeue[i], 0);
        ASSERT_LT(requeue[i], kBuffers);
        camera_queue[(qhead + qlen++) % 64] = requeue[i];
      }
      held = w == Wait::kFrame ? slot : -1;
      shown += w == Wait::kFrame ? 1 : 0;
    }
    // Conservation: queued + held + (completed but not yet acquired) == kBuffers.
    // Pending ones are those neither queued nor held.
    ASSERT_LE(qlen + (held >= 0 ? 1 : 0), kBuffers) << "step " << step;
    int seen[kBuffers] = {};
    for (int i = 0; i < qlen; ++i) ++seen[camera_queue[(qhead + i) % 64]];
    if (held >= 0) ++seen[held];
    for (int s = 0; s < kBuffers; ++s)
      ASSERT_LE(seen[s], 1) << "slot " << s << " duplicated at step " << step;
  }
  // Drain: the last Acquire shows the newest pending frame and re-queues the rest, so every
  // good frame is now either shown or dropped, and sensor gaps are dropped too.
  int slot = -1, requeue[kMaxCameraBuffers], n = 0;
  if (r.Acquire(0, &slot, requeue, &n) == Wait::kFrame) ++shown;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(r.delivered(), shown);
  EXPECT_EQ(r.dropped(), completed_ok - shown + gaps);
  EXPECT_GT(shown, 100u);
}

}  // namespace
}  // namespace myoface::platform
