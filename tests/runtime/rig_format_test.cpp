// The compiled form: round trip, arena sizing, corruption (every byte flipped, every
// truncation, structural damage behind a valid CRC) and allocation-free loading.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "myoface/runtime/muscle_kernels.h"
#include "myoface/runtime/rig_compiler.h"
#include "myoface/runtime/rig_loader.h"
#include "test_rigs.h"

namespace myoface {
namespace {

// Independent bitwise CRC-32 (IEEE), not the runtime's table version.
uint32_t Crc32Bitwise(const uint8_t* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}
uint32_t U32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t{b[at]} | uint32_t{b[at + 1]} << 8 | uint32_t{b[at + 2]} << 16 |
         uint32_t{b[at + 3]} << 24;
}
void PutU32(std::vector<uint8_t>* b, size_t at, uint32_t v) {
  ASSERT_LE(at + 4, b->size());
  const uint8_t bytes[4] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                            static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)};
  std::memcpy(b->data() + at, bytes, 4);
}
void FixCrc(std::vector<uint8_t>* b) {
  PutU32(b, 12, Crc32Bitwise(b->data() + 16, b->size() - 16));
}

// Section table entry s (0-based): id, offset, size, count.
struct Entry {
  uint32_t id, offset, size, count;
};
Entry SectionAt(const std::vector<uint8_t>& b, int s) {
  const size_t at = 32 + 16 * static_cast<size_t>(s);
  return {U32(b, at), U32(b, at + 4), U32(b, at + 8), U32(b, at + 12)};
}

// A small rig so that the byte-by-byte loops stay fast.
RigSource SmallRig() {
  RigSource rig = test::MakeGridRig(5, 1.0f);
  rig.name = "small";
  MuscleSource m;
  m.name = "lin";
  m.kind = MuscleKind::kLinear;
  m.attachment = {-2, 0, 0};
  m.insertion = {1, 0, 0};
  m.zone_deg = 45;
  m.fall_start = 1;
  m.fall_end = 4;
  m.action_units = {12};
  rig.muscles.push_back(m);
  MuscleSource r;
  r.name = "rot";
  r.kind = MuscleKind::kRotation;
  r.pivot = {0, 2, 0};
  r.axis = {1, 0, 0};
  r.degrees_per_unit = 10;
  r.group = "low";
  rig.muscles.push_back(r);
  rig.groups.push_back({"low", {{0, 1.0f}, {1, 0.5f}, {2, 0.25f}}});
  rig.feature_points.push_back({"p", 12, 30, "9.3", true});
  rig.expressions.push_back({"x", {{"lin", 0.5f}}});
  return rig;
}

TEST(RigFormat, HeaderFieldsAndChecksumAreAsDocumented) {
  std::vector<uint8_t> blob;
  ASSERT_TRUE(CompileRig(SmallRig(), &blob).ok());
  ASSERT_GE(blob.size(), 32u + 10 * 16);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(blob.data()), 4), "MYOF");
  EXPECT_EQ(U32(blob, 4), kMyoFormatVersion);
  EXPECT_EQ(U32(blob, 8), blob.size());
  EXPECT_EQ(U32(blob, 12), Crc32Bitwise(blob.data() + 16, blob.size() - 16));
  EXPECT_EQ(U32(blob, 16), 32u);
  EXPECT_EQ(U32(blob, 20), 10u);
  const uint32_t record[11] = {0, 64, 12, 12, 232, 8, 68, 48, 4, 16, 8};
  uint32_t prev_end = 32 + 160;
  for (int s = 0; s < 10; ++s) {
    const Entry e = SectionAt(blob, s);
    EXPECT_EQ(e.id, static_cast<uint32_t>(s + 1));
    EXPECT_EQ(e.offset % 16, 0u);
    EXPECT_GE(e.offset, prev_end);
    EXPECT_EQ(e.size, e.count * record[s + 1]) << "section " << s + 1;
    prev_end = e.offset + e.size;
  }
  EXPECT_EQ(SectionAt(blob, 1).count, 25u);  // vertices
  EXPECT_EQ(SectionAt(blob, 2).count, 32u);  // triangles
  EXPECT_EQ(SectionAt(blob, 3).count, 2u);   // muscles
  EXPECT_EQ(SectionAt(blob, 9).count, 3u);   // rotation weights
}

TEST(RigFormat, RoundTripKeepsEverything) {
  const RigSource src = test::MakeAllKindsRig();
  test::LoadedRig l = test::CompileAndLoad(src);
  ASSERT_NE(l.rig, nullptr);
  const Rig& rig = *l.rig;
  EXPECT_STREQ(rig.name(), "all-kinds");
  EXPECT_STREQ(rig.units(), "test");
  ASSERT_EQ(rig.num_vertices(), src.vertices.size());
  for (uint32_t v = 0; v < rig.num_vertices(); ++v)
    for (int a = 0; a < 3; ++a) ASSERT_EQ(rig.neutral_xyz()[3 * v + a], src.vertices[v][a]);
  ASSERT_EQ(rig.num_triangles(), src.triangles.size());
  for (uint32_t t = 0; t < rig.num_triangles(); ++t)
    for (int a = 0; a < 3; ++a) ASSERT_EQ(rig.triangles()[3 * t + a], src.triangles[t][a]);
  ASSERT_EQ(rig.num_muscles(), static_cast<int>(src.muscles.size()));
  for (int i = 0; i < rig.num_muscles(); ++i) {
    const RigMuscle& m = rig.muscle(i);
    EXPECT_STREQ(m.name, src.muscles[i].name.c_str());
    EXPECT_EQ(m.params.kind, src.muscles[i].kind);
    EXPECT_EQ(m.range_lo, src.muscles[i].range_lo);
    EXPECT_EQ(m.range_hi, src.muscles[i].range_hi);
    ASSERT_EQ(m.num_aus, src.muscles[i].action_units.size());
    for (uint32_t a = 0; a < m.num_aus; ++a) EXPECT_EQ(m.aus[a], src.muscles[i].action_units[a]);
    EXPECT_EQ(rig.FindMuscle(m.name), i);
  }
  EXPECT_EQ(rig.muscle(0).mirror, 1);
  EXPECT_EQ(rig.muscle(1).mirror, 0);
  EXPECT_EQ(rig.muscle(2).mirror, -1);
  EXPECT_EQ(rig.FindMuscle("nope"), -1);
  ASSERT_EQ(rig.num_feature_points(), static_cast<int>(src.feature_points.size()));
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    const RigFeaturePoint& f = rig.feature_point(k);
    EXPECT_STREQ(f.name, src.feature_points[k].name.c_str());
    EXPECT_EQ(f.vertex, src.feature_points[k].vertex);
    EXPECT_EQ(f.ibug, src.feature_points[k].ibug);
    EXPECT_STREQ(f.fdp, src.feature_points[k].fdp.c_str());
    EXPECT_EQ(f.rigid != 0, src.feature_points[k].rigid);
  }
  EXPECT_EQ(rig.FindFeaturePoint("chin"), 3);
  ASSERT_EQ(rig.num_expressions(), 3);
  EXPECT_EQ(rig.FindExpression("smile"), 1);
  const float* smile = rig.expression_contractions(1);
  EXPECT_FLOAT_EQ(smile[0], 0.8f);
  EXPECT_FLOAT_EQ(smile[1], 0.6f);
  for (int i = 2; i < rig.num_muscles(); ++i) EXPECT_EQ(smile[i], 0.0f);
  EXPECT_EQ(rig.expression_contractions(2)[4], 1.0f);

  // Identical tables: each loaded entry equals the kernel at the neutral vertex times weight,
  // and compiling again gives the same bytes.
  for (int i = 0; i < rig.num_muscles(); ++i) {
    if (rig.muscle(i).params.kind == MuscleKind::kRotation) continue;
    uint32_t n = 0;
    const InfluenceEntry* e = rig.influence(i, &n);
    const MuscleSource& ms = src.muscles[i];
    std::vector<float> weight(src.vertices.size(),
                              ms.group_mode == GroupMode::kWeight ? 0.0f : 1.0f);
    for (const auto& g : src.groups)
      if (g.name == ms.group)
        for (const auto& mem : g.members)
          weight[mem.first] = ms.group_mode == GroupMode::kExclude ? 0.0f : mem.second;
    uint32_t expected_entries = 0;
    for (uint32_t v = 0; v < src.vertices.size(); ++v) {
      float d[3];
      MuscleDisplacement(MuscleParamsFrom(ms), rig.neutral_xyz() + 3 * v, d);
      expected_entries += weight[v] != 0.0f && (d[0] != 0.0f || d[1] != 0.0f || d[2] != 0.0f);
    }
    EXPECT_EQ(n, expected_entries) << ms.name;
    for (uint32_t k = 0; k < n; ++k) {
      float d[3];
      MuscleDisplacement(MuscleParamsFrom(ms), rig.neutral_xyz() + 3 * e[k].vertex, d);
      for (int a = 0; a < 3; ++a)
        ASSERT_EQ(e[k].d[a], d[a] * weight[e[k].vertex]) << ms.name << " entry " << k;
    }
  }
  std::vector<uint8_t> again;
  ASSERT_TRUE(CompileRig(src, &again).ok());
  EXPECT_EQ(again, l.blob);
  // Rotation weights: the "lower" group members with weight > 0, sorted.
  uint32_t nr = 0;
  const VertexWeight* w = rig.rotation_weights(4, &nr);
  size_t expected = 0;
  for (const auto& mem : src.groups[2].members) expected += mem.second > 0;
  EXPECT_EQ(nr, expected);
  for (uint32_t k = 1; k < nr; ++k) EXPECT_LT(w[k - 1].vertex, w[k].vertex);
}

TEST(RigFormat, ArenaBytesIsEnoughAtAnyAlignmentAndNoMore) {
  std::vector<uint8_t> blob;
  ASSERT_TRUE(CompileRig(test::MakeAllKindsRig(), &blob).ok());
  size_t bytes = 0;
  ASSERT_TRUE(RigArenaBytes(blob.data(), blob.size(), &bytes).ok());
  EXPECT_GE(bytes, blob.size() - 32 - 160);
  alignas(64) static unsigned char buf[1 << 18];
  ASSERT_LE(bytes + 64, sizeof buf);
  for (size_t shift = 0; shift < 16; ++shift) {
    Arena arena(buf + shift, bytes);
    const Rig* rig = nullptr;
    const Status st = LoadRig(blob.data(), blob.size(), &arena, &rig);
    ASSERT_TRUE(st.ok()) << "shift " << shift << ": " << st.message();
    EXPECT_LE(arena.used(), bytes);
    EXPECT_EQ(rig->arena_bytes(), arena.used());
  }
  // 16 bytes short at a 16-aligned start cannot fit: a clear out-of-memory error, arena untouched.
  Arena small(buf, bytes - 31);
  const Rig* rig = reinterpret_cast<const Rig*>(&small);
  const Status st = LoadRig(blob.data(), blob.size(), &small, &rig);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::string(st.message()).find("missing"), std::string::npos) << st.message();
  EXPECT_EQ(rig, nullptr);
  EXPECT_EQ(small.used(), 0u);
}

TEST(RigFormat, LoadingAllocatesNothing) {
  std::vector<uint8_t> blob;
  ASSERT_TRUE(CompileRig(test::MakeAllKindsRig(), &blob).ok());
  size_t bytes = 0;
  ASSERT_TRUE(RigArenaBytes(blob.data(), blob.size(), &bytes).ok());
  std::vector<unsigned char> buf(bytes);
  Arena arena(buf.data(), buf.size());
  const Rig* rig = nullptr;
  uint64_t allocs = 0;
  {
    test::AllocCounter counter;
    const Status st = LoadRig(blob.data(), blob.size(), &arena, &rig);
    allocs = counter.count();
    ASSERT_TRUE(st.ok()) << st.message();
  }
  EXPECT_EQ(allocs, 0u);
}

TEST(RigFormat, EveryByteFlippedIsALoadError) {
  std::vector<uint8_t> blob;
  ASSERT_TRUE(CompileRig(SmallRig(), &blob).ok());
  size_t bytes = 0;
  ASSERT_TRUE(RigArenaBytes(blob.data(), blob.size(), &bytes).ok());
  std::vector<unsigned char> buf(bytes + 64);
  int failures = 0;
  for (size_t i = 0; i < blob.size(); ++i) {
    for (uint8_t mask : {uint8_t{0x01}, uint8_t{0x80}, uint8_t{0xFF}}) {
      std::vector<uint8_t> bad = blob;
      bad[i] ^= mask;
      Arena arena(buf.data(), buf.size());
      const Rig* rig = nullptr;
      const Status st = LoadRig(bad.data(), bad.size(), &arena, &rig);
      if (st.ok() || rig != nullptr || arena.used() != 0) {
        ADD_FAILURE() << "byte " << i << " ^ " << int{mask} << " loaded";
        if (++failures > 5) return;
      }
    }
  }
}

TEST(RigFormat, EveryTruncationIsALoadError) {
  std::vector<uint8_t> blob;
  ASSERT_TRUE(CompileRig(SmallRig(), &blob).ok());
  std::vector<unsigned char> buf(1 << 16);
  for (size_t n = 0; n < blob.size(); ++n) {
    Arena arena(buf.data(), buf.size());
    const Rig* rig = nullptr;
    std::vector<uint8_t> cut(blob.begin(), blob.begin() + static_cast<long>(n));
    ASSERT_FALSE(LoadRig(cut.data(), cut.size(), &arena, &rig).ok()) << "length " << n;
    size_t bytes = 0;
    ASSERT_FALSE(RigArenaBytes(cut.data(), cut.size(), &bytes).ok()) << "length " << n;
  }
}

// With the CRC recomputed, only the structural checks stand between a damaged blob and the
// deformer. No value of any byte may crash the loader; loads that succeed must be usable.
TEST(RigFormat, StructuralChecksBehindAValidCrcNeverCrash) {
  std::vector<uint8_t> blob;
  ASSERT_TRUE(CompileRig(SmallRig(), &blob).ok());
  std::vector<unsigned char> buf(1 << 16);
  int loaded = 0, rejected = 0;
  for (size_t i = 16; i < blob.size(); ++i) {
    for (uint8_t value :
         {uint8_t{0x00}, uint8_t{0x7F}, uint8_t{0xFF}, static_cast<uint8_t>(blob[i] + 1)}) {
      std::vector<uint8_t> bad = blob;
      if (bad[i] == value) continue;
      bad[i] = value;
      FixCrc(&bad);
      Arena arena(buf.data(), buf.size());
      const Rig* rig = nullptr;
      const Status st = LoadRig(bad.data(), bad.size(), &arena, &rig);
      if (!st.ok()) {
        ++rejected;
        EXPECT_EQ(rig, nullptr);
        continue;
      }
      ++loaded;
      // Whatever loaded holds only in-range indices: touch every one.
      for (uint32_t t = 0; t < rig->num_triangles() * 3; ++t)
        ASSERT_LT(rig->triangles()[t], rig->num_vertices());
      for (int m = 0; m < rig->num_muscles(); ++m) {
        uint32_t n = 0;
        const InfluenceEntry* e = rig->influence(m, &n);
        for (uint32_t k = 0; k < n; ++k) ASSERT_LT(e[k].vertex, rig->num_vertices());
        const VertexWeight* w = rig->rotation_weights(m, &n);
        for (uint32_t k = 0; k < n; ++k) ASSERT_LT(w[k].vertex, rig->num_vertices());
      }
      for (int k = 0; k < rig->num_feature_points(); ++k)
        ASSERT_LT(rig->feature_point(k).vertex, rig->num_vertices());
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(loaded, 0);  // e.g. a vertex coordinate changed: still a valid rig
}

TEST(RigFormat, ErrorsNameTheSectionAndValue) {
  std::vector<uint8_t> blob;
  ASSERT_TRUE(CompileRig(SmallRig(), &blob).ok());
  std::vector<unsigned char> buf(1 << 16);
  const auto load = [&](const std::vector<uint8_t>& b) {
    Arena arena(buf.data(), buf.size());
    const Rig* rig = nullptr;
    return LoadRig(b.data(), b.size(), &arena, &rig);
  };
  {  // a triangle index past the vertex count
    std::vector<uint8_t> b = blob;
    PutU32(&b, SectionAt(b, 2).offset + 4, 25);
    FixCrc(&b);
    const Status st = load(b);
    EXPECT_EQ(st.code(), StatusCode::kCorrupt);
    EXPECT_NE(std::string(st.message()).find("triangles"), std::string::npos) << st.message();
    EXPECT_NE(std::string(st.message()).find("25"), std::string::npos) << st.message();
  }
  {  // a degenerate muscle: insertion moved onto the attachment
    std::vector<uint8_t> b = blob;
    const uint32_t m0 = SectionAt(b, 3).offset;
    std::memcpy(&b[m0 + 48 + 4 + 12], &b[m0 + 48 + 4], 12);  // insertion := attachment
    FixCrc(&b);
    const Status st = load(b);
    EXPECT_EQ(st.code(), StatusCode::kCorrupt);
    EXPECT_NE(std::string(st.message()).find("zero length"), std::string::npos) << st.message();
    EXPECT_NE(std::string(st.message()).find("lin"), std::string::npos) << st.message();
  }
  // The loader makes the source validator's own check (CheckMuscleParams): faults that
  // compiling refuses are refused in a blob too, named the same way. (The loader used to
  // accept a linear zone over 180 degrees and a rotation of 0 degrees per unit.)
  {
    RigSource src = SmallRig();
    src.muscles[0].zone_deg = 200;  // linear: must lie in (0, 180]
    std::vector<uint8_t> unused;
    const Status compiled = CompileRig(src, &unused);
    EXPECT_NE(std::string(compiled.message()).find("zone_deg"), std::string::npos)
        << compiled.message();
    std::vector<uint8_t> b = blob;
    const uint32_t m0 = SectionAt(b, 3).offset;
    const float zone = 200.0f;
    std::memcpy(&b[m0 + 48 + 4 + 24], &zone, 4);  // name, kind, attachment, insertion, zone_deg
    FixCrc(&b);
    const Status st = load(b);
    EXPECT_EQ(st.code(), StatusCode::kCorrupt);
    EXPECT_NE(std::string(st.message()).find("zone_deg = 200"), std::string::npos) << st.message();
  }
  {
    RigSource src = SmallRig();
    src.muscles[1].degrees_per_unit = 0;  // a rotation that turns nothing
    std::vector<uint8_t> unused;
    const Status compiled = CompileRig(src, &unused);
    EXPECT_NE(std::string(compiled.message()).find("degrees_per_unit"), std::string::npos)
        << compiled.message();
    std::vector<uint8_t> b = blob;
    const uint32_t m1 = SectionAt(b, 3).offset + static_cast<uint32_t>(sizeof(RigMuscle));
    const float zero = 0.0f;
    std::memcpy(&b[m1 + 48 + offsetof(MuscleParams, degrees_per_unit)], &zero, 4);
    FixCrc(&b);
    const Status st = load(b);
    EXPECT_EQ(st.code(), StatusCode::kCorrupt);
    EXPECT_NE(std::string(st.message()).find("degrees_per_unit"), std::string::npos)
        << st.message();
    EXPECT_NE(std::string(st.message()).find("rot"), std::string::npos) << st.message();
  }
  {  // wrong version is reported as such
    std::vector<uint8_t> b = blob;
    PutU32(&b, 4, 7);
    const Status st = load(b);
    EXPECT_NE(std::string(st.message()).find("version is 7"), std::string::npos) << st.message();
  }
  {  // a section offset that is not aligned
    std::vector<uint8_t> b = blob;
    PutU32(&b, 32 + 16 * 4 + 4, SectionAt(b, 4).offset + 4);
    FixCrc(&b);
    const Status st = load(b);
    EXPECT_NE(std::string(st.message()).find("group_weights"), std::string::npos) << st.message();
  }
}

}  // namespace
}  // namespace myoface
