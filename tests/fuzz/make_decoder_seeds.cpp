// Writes the seed corpora of the three decoder fuzz targets from the project's own
// encoders: real datagrams for a few deterministic frames (tests/sinks fixtures), with
// and without landmarks, plus a valid failed-face frame. Run once by hand (docs/fuzzing.md):
//   make_decoder_seeds tests/fuzz/corpus
// and commit the result; the hand-broken seeds are made by the same program.
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "myoface/platform/sinks/datagram_batch.h"
#include "myoface/platform/sinks/frame_encoder.h"
#include "sink_test_util.h"

namespace {

using namespace myoface;
using namespace myoface::sinks;

void Write(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() ||
      std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::exit(1);
  }
}

std::vector<uint8_t> Datagram(const DatagramBatch& b, int i) {
  return std::vector<uint8_t>(b.data[i], b.data[i] + b.size[i]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  test::TestRig rig;
  const StreamNames names = rig.names();
  auto batch = std::make_unique<DatagramBatch>();
  const std::vector<uint8_t> marker = {0xFF, 0xFE, 0xFD, 0xFC};

  for (Protocol p : {Protocol::kMyoface, Protocol::kVmc, Protocol::kOpenSeeFace}) {
    const std::string sub = dir + "/" + ProtocolName(p) + "_decoder/";
    ::mkdir(sub.c_str(), 0755);  // exists already: fine, the writes below report real errors
    EncoderOptions options;
    options.send_landmarks = true;
    std::unique_ptr<FrameEncoder> encoder = CreateEncoder(p);
    if (!encoder->Init(names, options).ok()) return 1;
    std::vector<uint8_t> all;  // myoface: every datagram of the first frame, marker-separated
    for (int n = 0; n < 2; ++n) {
      FaceState state = test::MakeState(rig, n);
      if (n == 1) {  // a frame without a face (valid datagram, success = false)
        state.valid = false;
        state.reason = InvalidReason::kNoFace;
      }
      Landmarks lm = test::MakeLandmarks(n, /*with_missing=*/n == 0);
      StreamFrame frame;
      frame.state = &state;
      frame.landmarks = &lm;
      frame.unix_time_s = 1.7e9 + n / 30.0;
      if (!encoder->Encode(frame, batch.get()).ok()) return 1;
      for (int i = 0; i < batch->count; ++i) {
        Write(sub + "frame" + std::to_string(n) + "_datagram" + std::to_string(i) + ".bin",
              Datagram(*batch, i));
        if (n == 0) {
          if (!all.empty()) all.insert(all.end(), marker.begin(), marker.end());
          const std::vector<uint8_t> d = Datagram(*batch, i);
          all.insert(all.end(), d.begin(), d.end());
        }
      }
      if (n == 0) {
        std::vector<uint8_t> d = Datagram(*batch, 0);
        Write(sub + "broken_truncated.bin",
              std::vector<uint8_t>(d.begin(), d.begin() + d.size() / 2 + 1));
        d[d.size() / 3] ^= 0x40;
        Write(sub + "broken_bitflip.bin", d);
      }
    }
    if (p == Protocol::kMyoface) Write(sub + "frame0_all_datagrams.bin", all);
  }
  return 0;
}
