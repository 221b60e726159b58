// Google Benchmark: per-frame cost of each encoder, of a loopback UDP send, and of the
// CSV/FAP writers. Results go into docs/performance.md ("## Sinks") with this command.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>

#include "myoface/platform/sinks/csv_record_writer.h"
#include "myoface/platform/sinks/fap_writer.h"
#include "myoface/platform/sinks/frame_encoder.h"
#include "myoface/platform/sinks/udp_receiver.h"
#include "myoface/platform/sinks/udp_sender.h"
#include "sink_test_util.h"

#include <cstdio>
#include <cstdlib>

namespace {
// A benchmark whose set-up failed measures nothing: stop with the reason.
void Must(const myoface::Status& st) {
  if (!st.ok()) {
    std::fprintf(stderr, "benchmark set-up failed: %s\n", st.message());
    std::abort();
  }
}
}  // namespace

namespace myoface::sinks {
namespace {

void BM_Encode(benchmark::State& st, Protocol p, bool landmarks) {
  test::TestRig rig;
  auto enc = CreateEncoder(p);
  EncoderOptions opt;
  opt.send_landmarks = landmarks;
  Must(enc->Init(rig.names(), opt));
  auto batch = std::make_unique<DatagramBatch>();
  FaceState s = test::MakeState(rig, 1);
  Landmarks lm = test::MakeLandmarks(1);
  float pts[68 * 3] = {};
  size_t bytes = 0;
  for (auto _ : st) {
    Must(enc->Encode({&s, &lm, pts, 1.7e9}, batch.get()));
    for (int i = 0; i < batch->count; ++i) bytes += batch->size[i];
    benchmark::DoNotOptimize(batch->data[0][0]);
  }
  st.SetBytesProcessed(static_cast<int64_t>(bytes));
}
BENCHMARK_CAPTURE(BM_Encode, myoface, Protocol::kMyoface, false);
BENCHMARK_CAPTURE(BM_Encode, myoface_with_landmarks, Protocol::kMyoface, true);
BENCHMARK_CAPTURE(BM_Encode, vmc, Protocol::kVmc, false);
BENCHMARK_CAPTURE(BM_Encode, openseeface, Protocol::kOpenSeeFace, false);

/// One datagram of `size` bytes to a loopback receiver that drains nothing (the kernel
/// drops when its queue is full; the sender's cost is what is measured).
void BM_UdpSendLoopback(benchmark::State& st) {
  UdpReceiver rx;
  Must(rx.Bind("127.0.0.1", 0));
  UdpSender tx;
  Must(tx.Open(("127.0.0.1:" + std::to_string(rx.port())).c_str(), nullptr));
  static uint8_t msg[1785] = {};
  const size_t size = static_cast<size_t>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(tx.Send(msg, size));
  st.counters["errors"] = static_cast<double>(tx.stats().total_errors());
}
BENCHMARK(BM_UdpSendLoopback)->Arg(600)->Arg(1128)->Arg(1785);

void BM_CsvRecordRow(benchmark::State& st) {
  test::TestRig rig;
  CsvRecordWriter w;
  Must(w.Open("/dev/null", rig.names()));
  FaceState s = test::MakeState(rig, 1);
  for (auto _ : st) Must(w.Write(s));
  Must(w.Close());
}
BENCHMARK(BM_CsvRecordRow);

void BM_FapFrame(benchmark::State& st) {
  test::TestRig rig;
  FapConfig cfg;
  cfg.fdp.p3_5[0] = 30;
  cfg.fdp.p3_5[1] = 40;
  cfg.fdp.p3_6[0] = -30;
  cfg.fdp.p3_6[1] = 40;
  cfg.fdp.p2_2[1] = -20;
  cfg.fdp.p8_3[0] = 25;
  cfg.fdp.p8_4[0] = -25;
  cfg.fdp.p3_1[1] = 45;
  cfg.fdp.p3_3[1] = 35;
  float neutral[68 * 3] = {};
  cfg.neutral_points3d = neutral;
  FapWriter w;
  Must(w.Open("/dev/null", cfg));
  FaceState s = test::MakeState(rig, 1);
  s.valid = true;
  for (auto _ : st) w.Write({&s, nullptr, neutral, 0});
  Must(w.Close());
}
BENCHMARK(BM_FapFrame);

}  // namespace
}  // namespace myoface::sinks

BENCHMARK_MAIN();
