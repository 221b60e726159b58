// A downstream program that embeds the installed frame pipeline (docs/embedding.md), the
// way a user's own application would instead of running `myoface run`:
//   the compiled-in default rig -> FramePipeline with the platform's frame source for a
//   clip (argv[1]: an image, a directory of images or a Y4M) and its dlib landmark
//   detector -> the receivers' retargeting stage -> a FrameSink of this program's own.
// It runs the clip twice, single-threaded and pipelined, and exits 0 only if every frame
// reached the sink, a face was solved on each, and what the sink saw is finite and the
// same in both modes (the pipelined mode changes no output).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "myoface/pipeline/frame_pipeline.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_loader.h"

namespace {

// This program's output: keeps the first muscle values and the jaw-open blend shape of
// each frame (a fixed table, no allocation in Consume).
class KeepSink final : public myoface::FrameSink {
 public:
  static constexpr int kMaxFrames = 64;
  const char* name() const override { return "consumer"; }
  myoface::SinkKind kind() const override { return myoface::SinkKind::kView; }
  myoface::Status Consume(const myoface::StreamFrame& frame) override {
    if (frames_ < kMaxFrames) {
      Row& r = rows_[frames_];
      r.valid = frame.state->valid;
      r.muscles = frame.state->num_muscles;
      for (int m = 0; m < r.muscles && m < kKept; ++m) r.c[m] = frame.state->contraction[m];
      r.has_receiver = frame.receiver != nullptr;
      r.jaw_open = frame.receiver ? frame.receiver->arkit[myoface::sinks::kJawOpen] : -1.0f;
    }
    ++frames_;
    return myoface::Status::Ok();
  }
  myoface::SinkCounters counters() const override {
    myoface::SinkCounters c;
    c.frames = c.units = static_cast<uint64_t>(frames_);
    return c;
  }
  void PrintSummary(std::FILE* out) const override {
    std::fprintf(out, "consumer sink: %d frames\n", frames_);
  }

  static constexpr int kKept = 8;
  struct Row {
    bool valid = false, has_receiver = false;
    int muscles = 0;
    float c[kKept] = {};
    float jaw_open = 0;
  };
  int frames_ = 0;
  Row rows_[kMaxFrames];
};

int Fail(const char* what, const myoface::Status& st) {
  std::fprintf(stderr, "consumer_pipeline: %s: %s\n", what, st.message());
  return 1;
}

// One run of the clip through a pipeline with `threads`; fills *sink.
int RunOnce(const myoface::Rig& rig, const char* clip, int threads, KeepSink* sink) {
  myoface::platform::FrameSourceOptions so;
  so.max_width = 1024;
  so.max_height = 1024;
  std::unique_ptr<myoface::FrameSource> source = myoface::platform::MakeFrameSource(clip, so);
  if (!source)
    return Fail("frame source",
                myoface::Status::Error(myoface::StatusCode::kUnavailable, "%s", clip));
  myoface::platform::DlibLandmarkDetector detector;
  myoface::pipeline::PipelineConfig config;
  config.threads = threads;
  config.max_width = so.max_width;
  config.max_height = so.max_height;
  config.solver.smoothing.enabled = false;  // each frame on its own: both modes comparable
  myoface::pipeline::FramePipeline pipe;
  myoface::Status st = pipe.Init(rig, config, source.get(), &detector);
  if (!st.ok()) return Fail("pipeline init", st);
  myoface::sinks::RetargetStage retarget;
  st = retarget.Init(pipe.names());
  if (st.ok()) st = pipe.AddStage(&retarget);
  if (st.ok()) st = pipe.AddSink(sink);
  if (st.ok()) st = pipe.Prepare();
  if (!st.ok()) return Fail("pipeline prepare", st);
  const myoface::pipeline::RunEnd end = pipe.Run(nullptr);
  pipe.CloseSinks();
  if (end != myoface::pipeline::RunEnd::kInputEnded) return Fail("run", pipe.end_status());
  const myoface::pipeline::RunCounters& c = pipe.counters();
  std::printf("threads %d: %llu frames, face on %llu, solved %llu\n", threads,
              static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.faces),
              static_cast<unsigned long long>(c.solved));
  if (c.frames == 0 || c.solved != c.frames || static_cast<uint64_t>(sink->frames_) != c.frames) {
    std::fprintf(stderr,
                 "consumer_pipeline: threads %d: not every frame was solved and delivered\n",
                 threads);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer_pipeline CLIP\n");
    return 2;
  }
  std::size_t blob_size = 0, arena_bytes = 0;
  const uint8_t* blob = myoface::DefaultRigBlob(&blob_size);
  myoface::Status st = myoface::RigArenaBytes(blob, blob_size, &arena_bytes);
  if (!st.ok()) return Fail("default rig", st);
  std::vector<unsigned char> rig_memory(arena_bytes);
  myoface::Arena rig_arena(rig_memory.data(), rig_memory.size());
  const myoface::Rig* rig = nullptr;
  st = myoface::LoadRig(blob, blob_size, &rig_arena, &rig);
  if (!st.ok()) return Fail("load default rig", st);

  static KeepSink single, pipelined;
  if (RunOnce(*rig, argv[1], 1, &single) != 0) return 1;
  if (RunOnce(*rig, argv[1], 2, &pipelined) != 0) return 1;
  if (single.frames_ != pipelined.frames_) {
    std::fprintf(stderr, "consumer_pipeline: %d frames single-threaded, %d pipelined\n",
                 single.frames_, pipelined.frames_);
    return 1;
  }
  for (int f = 0; f < single.frames_ && f < KeepSink::kMaxFrames; ++f) {
    const KeepSink::Row& a = single.rows_[f];
    const KeepSink::Row& b = pipelined.rows_[f];
    if (!a.valid || !a.has_receiver || !(a.jaw_open >= 0.0f && a.jaw_open <= 1.0f)) {
      std::fprintf(stderr, "consumer_pipeline: frame %d: no valid state or receiver values\n", f);
      return 1;
    }
    for (int m = 0; m < a.muscles && m < KeepSink::kKept; ++m) {
      if (!std::isfinite(a.c[m]) || std::memcmp(&a.c[m], &b.c[m], sizeof(float)) != 0) {
        std::fprintf(stderr,
                     "consumer_pipeline: frame %d muscle %d: %g single-threaded, %g pipelined\n", f,
                     m, a.c[m], b.c[m]);
        return 1;
      }
    }
  }
  std::printf("pipeline: %d frames, the same contractions in both modes\n", single.frames_);
  return 0;
}
