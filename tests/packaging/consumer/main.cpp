// A downstream program built against an installed myoface (tests/packaging/check_install.sh
// builds it twice: with find_package(myoface) and with pkg-config; docs/embedding.md shows
// both). It uses only installed headers and libraries:
//   * the runtime path: the compiled-in default rig loaded into an arena, posed with its
//     "happiness" expression by the deformer (the vertices must move);
//   * the platform layer: the image given as argv[1] read through the frame source
//     factory (stb_image inside myoface::platform).
// Exit status 0 only if all of it worked.
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_loader.h"

namespace {

int Fail(const char* what, const myoface::Status& st) {
  std::fprintf(stderr, "consumer: %s: %s\n", what, st.message());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer IMAGE\n");
    return 2;
  }
  // Runtime: load the default rig and pose it.
  std::size_t blob_size = 0, arena_bytes = 0;
  const uint8_t* blob = myoface::DefaultRigBlob(&blob_size);
  myoface::Status st = myoface::RigArenaBytes(blob, blob_size, &arena_bytes);
  if (!st.ok()) return Fail("default rig", st);
  std::vector<unsigned char> rig_memory(arena_bytes);
  myoface::Arena rig_arena(rig_memory.data(), rig_memory.size());
  const myoface::Rig* rig = nullptr;
  st = myoface::LoadRig(blob, blob_size, &rig_arena, &rig);
  if (!st.ok()) return Fail("load default rig", st);

  std::vector<unsigned char> work_memory(myoface::Deformer::ArenaBytes(*rig));
  myoface::Arena work_arena(work_memory.data(), work_memory.size());
  myoface::Deformer deformer;
  st = deformer.Init(*rig, &work_arena);
  if (!st.ok()) return Fail("deformer", st);
  const int e = rig->FindExpression("happiness");
  if (e < 0) {
    std::fprintf(stderr, "consumer: the default rig has no expression \"happiness\"\n");
    return 1;
  }
  const std::size_t n = static_cast<std::size_t>(rig->num_vertices()) * 3;
  std::vector<float> neutral(n), posed(n);
  std::vector<float> zero(static_cast<std::size_t>(rig->num_muscles()), 0.0f);
  st = deformer.Deform(zero.data(), neutral.data());
  if (!st.ok()) return Fail("deform neutral", st);
  st = deformer.Deform(rig->expression_contractions(e), posed.data());
  if (!st.ok()) return Fail("deform happiness", st);
  float moved = 0;
  for (std::size_t i = 0; i < n; ++i) moved = std::fmax(moved, std::fabs(posed[i] - neutral[i]));
  std::printf("default rig %s: %u vertices, %d muscles; happiness moves a vertex by %.4f\n",
              myoface::DefaultRigSourceName(), rig->num_vertices(), rig->num_muscles(), moved);
  if (!(moved > 0)) {
    std::fprintf(stderr, "consumer: happiness did not move the face\n");
    return 1;
  }

  // Platform: one frame of the image.
  myoface::platform::FrameSourceOptions options;
  options.max_width = 4096;
  options.max_height = 4096;
  std::unique_ptr<myoface::FrameSource> source =
      myoface::platform::MakeFrameSource(argv[1], options);
  st = source->Open();
  if (!st.ok()) return Fail("open image", st);
  myoface::GrayView view;
  myoface::Status why;
  if (source->Next(&view, &why) != myoface::FrameResult::kFrame) return Fail("read image", why);
  std::printf("image %s: %dx%d\n", source->Describe(), view.width, view.height);
  source->Close();
  return 0;
}
