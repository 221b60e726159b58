#pragma once
// StageTimes: per-stage latency statistics of the frame pipeline, in fixed memory. The last
// kWindow samples of each stage are kept in a ring so the summary can report median and
// p99 without allocating; the status line uses an exponential moving average.
#include <algorithm>
#include <chrono>
#include <cstdint>

namespace myoface::pipeline {

/// Stages of one frame, in order.
/// kQueue: the wait between the capture and the emit thread (pipelined mode; 0 otherwise).
/// kTotal: capture -> packet handed to the kernel, the sum of the others plus any wait.
enum Stage : int { kRead = 0, kLandmarks, kSolve, kDeform, kSinks, kQueue, kTotal, kNumStages };

/// Short names of the stages for the status line and summary.
inline const char* StageName(int s) {
  static const char* const kNames[kNumStages] = {"read",  "landmarks", "solve", "deform",
                                                 "sinks", "queue",     "total"};
  return kNames[s];
}

/// Monotonic seconds.
inline double NowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

/// Latency statistics per stage.
class StageTimes {
 public:
  static constexpr int kWindow = 2048;

  /// Records one sample of `stage`, seconds.
  void Add(int stage, double seconds) {
    Ring& r = rings_[stage];
    r.samples[r.next] = static_cast<float>(seconds);
    r.next = (r.next + 1) % kWindow;
    if (r.count < kWindow) ++r.count;
    r.ema = r.total == 0 ? seconds : 0.9 * r.ema + 0.1 * seconds;
    r.sum += seconds;
    r.max = std::max(r.max, seconds);
    ++r.total;
  }
  /// Largest sample ever recorded, seconds.
  double max(int stage) const { return rings_[stage].max; }
  /// Moving average, seconds.
  double ema(int stage) const { return rings_[stage].ema; }
  /// Mean over every sample, seconds.
  double mean(int stage) const {
    return rings_[stage].total ? rings_[stage].sum / rings_[stage].total : 0.0;
  }
  /// Samples recorded.
  uint64_t total(int stage) const { return rings_[stage].total; }
  /// Quantile q (0..1) of the recent window, seconds. Sorts a copy in a member scratch.
  double Quantile(int stage, double q) {
    const Ring& r = rings_[stage];
    if (r.count == 0) return 0.0;
    std::copy(r.samples, r.samples + r.count, scratch_);
    int k = static_cast<int>(q * (r.count - 1) + 0.5);
    std::nth_element(scratch_, scratch_ + k, scratch_ + r.count);
    return scratch_[k];
  }

 private:
  struct Ring {
    float samples[kWindow] = {};
    int next = 0;
    int count = 0;
    double ema = 0;
    double sum = 0;
    double max = 0;
    uint64_t total = 0;
  };
  Ring rings_[kNumStages];
  float scratch_[kWindow] = {};
};

}  // namespace myoface::pipeline
