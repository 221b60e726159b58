// Fuzz target: the compiled .myo rig loader. RigArenaBytes sizes the arena from the
// header, LoadRig validates every section; a rig that loads must then be safe to use, so
// the target deforms it (tables and normals) and walks every accessor, letting ASan catch
// any index the loader accepted but should not have.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "myoface/runtime/arena.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_loader.h"

namespace {

// Keeps one fuzz iteration small: a header may claim up to kMaxRigVertices; beyond this
// arena size the input is only sized, not loaded (the real loader accepts it, but a
// multi-megabyte allocation per run would make the fuzzer crawl).
constexpr std::size_t kMaxFuzzArenaBytes = 64u << 20;

void TouchRig(const myoface::Rig& rig) {
  volatile float sink = 0;
  for (int i = 0; i < rig.num_muscles(); ++i) {
    uint32_t n = 0;
    const myoface::InfluenceEntry* table = rig.influence(i, &n);
    for (uint32_t k = 0; k < n; ++k)
      sink = sink + table[k].d[0] + rig.neutral_xyz()[3 * table[k].vertex];
    const myoface::VertexWeight* rot = rig.rotation_weights(i, &n);
    for (uint32_t k = 0; k < n; ++k)
      sink = sink + rot[k].weight + rig.neutral_xyz()[3 * rot[k].vertex];
    const myoface::VertexWeight* group = rig.group_weights(i, &n);
    for (uint32_t k = 0; k < n; ++k)
      sink = sink + group[k].weight + rig.neutral_xyz()[3 * group[k].vertex];
  }
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    sink = sink + rig.neutral_xyz()[3 * rig.feature_point(k).vertex];
  }
  for (int e = 0; e < rig.num_expressions(); ++e) {
    for (int i = 0; i < rig.num_muscles(); ++i) sink = sink + rig.expression_contractions(e)[i];
    (void)rig.FindExpression(rig.expression(e).name);
  }
  for (int i = 0; i < rig.num_muscles(); ++i) (void)rig.FindMuscle(rig.muscle(i).name);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  std::size_t bytes = 0;
  if (!myoface::RigArenaBytes(data, size, &bytes).ok()) return 0;
  if (bytes > kMaxFuzzArenaBytes) return 0;
  // An exact-size arena: LoadRig must fit in what RigArenaBytes promised.
  void* buffer = std::aligned_alloc(64, (bytes + 63) / 64 * 64);
  myoface::Arena arena(buffer, bytes);
  const myoface::Rig* rig = nullptr;
  const myoface::Status st = myoface::LoadRig(data, size, &arena, &rig);
  if (st.ok()) {
    if (rig == nullptr) std::abort();
    TouchRig(*rig);
    std::vector<unsigned char> scratch_buffer(myoface::Deformer::ArenaBytes(*rig));
    myoface::Arena scratch(scratch_buffer.data(), scratch_buffer.size());
    myoface::Deformer deformer;
    if (deformer.Init(*rig, &scratch).ok()) {
      std::vector<float> c(static_cast<std::size_t>(rig->num_muscles()), 0.5f);
      std::vector<float> xyz(static_cast<std::size_t>(rig->num_vertices()) * 3);
      std::vector<float> normals(xyz.size());
      (void)deformer.Deform(c.data(), xyz.data(), normals.data());
    }
  } else if (rig != nullptr) {
    std::abort();  // a failed load must not hand out a rig
  }
  std::free(buffer);
  return 0;
}
