// Reading and checking a compact landmark model (.myl). See shape_model.h and
// shape_model_format.h. Everything the predictor will index is checked here once, so the
// per-frame path needs no checks beyond the image bounds.
#include <zlib.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>

#include "myoface/platform/input/shape_model.h"
#include "shape_model_format.h"

namespace myoface::platform {
namespace {

static_assert(sizeof(ShapeSplit) == sizeof(myl::Split), "ShapeSplit is the file's split record");

constexpr ErrorPrefix Corrupt{StatusCode::kCorrupt, ".myl"};

uint32_t Crc32Of(const unsigned char* data, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed it in chunks so a large file cannot overflow one.
  while (size > 0) {
    const uInt n = static_cast<uInt>(size > (1u << 30) ? (1u << 30) : size);
    crc = crc32(crc, data, n);
    data += n;
    size -= n;
  }
  return static_cast<uint32_t>(crc);
}

// The header's counts, checked against the limits; the expected record count of each section.
Status CheckHeader(const myl::Header& h, std::size_t size, uint64_t counts[myl::kNumSections + 1],
                   uint32_t record_bytes[myl::kNumSections + 1]) {
  if (std::memcmp(h.magic, myl::kMagic, 4) != 0) return Corrupt("header: magic is not \"MYLM\"");
  if (h.version != myl::kVersion)
    return Status::Error(StatusCode::kParseError,
                         ".myl: header: version is %u, this build reads version %u (recompile "
                         "the model with this build's `myoface compile-landmarks`)",
                         h.version, myl::kVersion);
  if (h.total_size != size)
    return Corrupt("header: total_size is %u but the file is %zu bytes", h.total_size, size);
  if (h.header_bytes != myl::kHeaderBytes)
    return Corrupt("header: header_bytes is %u, expected %u", h.header_bytes, myl::kHeaderBytes);
  if (h.section_count != myl::kNumSections)
    return Corrupt("header: section_count is %u, version %u has %u", h.section_count, myl::kVersion,
                   myl::kNumSections);
  if (h.flags != 0 || h.reserved[0] != 0 || h.reserved[1] != 0 || h.reserved[2] != 0)
    return Corrupt("header: flags/reserved are not 0");
  if (h.num_points < 2 || h.num_points > myl::kMaxPoints)
    return Corrupt("header: num_points %u outside 2..%u", h.num_points, myl::kMaxPoints);
  if (h.num_levels < 1 || h.num_levels > myl::kMaxLevels)
    return Corrupt("header: num_levels %u outside 1..%u", h.num_levels, myl::kMaxLevels);
  if (h.trees_per_level < 1 || h.trees_per_level > myl::kMaxTreesPerLevel)
    return Corrupt("header: trees_per_level %u outside 1..%u", h.trees_per_level,
                   myl::kMaxTreesPerLevel);
  if (h.tree_depth < 1 || h.tree_depth > myl::kMaxTreeDepth)
    return Corrupt("header: tree_depth %u outside 1..%u", h.tree_depth, myl::kMaxTreeDepth);
  if (h.features_per_level < 2 || h.features_per_level > myl::kMaxFeaturesPerLevel)
    return Corrupt("header: features_per_level %u outside 2..%u", h.features_per_level,
                   myl::kMaxFeaturesPerLevel);
  if (h.leaf_encoding != myl::kLeafInt8 && h.leaf_encoding != myl::kLeafInt16)
    return Corrupt("header: leaf_encoding %u unknown", h.leaf_encoding);
  const uint64_t p = h.num_points, l = h.num_levels, t = h.trees_per_level,
                 f = h.features_per_level;
  const uint64_t leaves = uint64_t{1} << h.tree_depth;
  counts[myl::kMeanShape] = 2 * p;
  counts[myl::kAnchors] = l * f;
  counts[myl::kDeltas] = 2 * l * f;
  counts[myl::kSplits] = l * t * (leaves - 1);
  counts[myl::kLeafScales] = l * t;
  counts[myl::kLeaves] = l * t * leaves * 2 * p;
  record_bytes[myl::kMeanShape] = sizeof(float);
  record_bytes[myl::kAnchors] = sizeof(uint16_t);
  record_bytes[myl::kDeltas] = sizeof(float);
  record_bytes[myl::kSplits] = sizeof(myl::Split);
  record_bytes[myl::kLeafScales] = sizeof(float);
  record_bytes[myl::kLeaves] = h.leaf_encoding == myl::kLeafInt8 ? 1 : 2;
  return Status::Ok();
}

bool AllFinite(const float* v, uint64_t n) {
  for (uint64_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

Status BindShapeModel(const void* blob, std::size_t size, ShapeModel* out) {
  *out = ShapeModel{};
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
  return Status::Error(StatusCode::kUnavailable, ".myl: big-endian hosts are not supported");
#endif
  if (blob == nullptr) return Status::Error(StatusCode::kInvalidArgument, ".myl: blob is null");
  if (reinterpret_cast<uintptr_t>(blob) % myl::kSectionAlign != 0)
    return Status::Error(StatusCode::kInvalidArgument, ".myl: blob is not %u-byte aligned",
                         myl::kSectionAlign);
  const auto* bytes = static_cast<const unsigned char*>(blob);
  const std::size_t table_end =
      myl::kHeaderBytes + std::size_t{myl::kNumSections} * myl::kSectionEntryBytes;
  if (size < table_end)
    return Corrupt("file is %zu bytes, the header and section table need %zu", size, table_end);
  myl::Header h;
  std::memcpy(&h, bytes, sizeof h);
  uint64_t counts[myl::kNumSections + 1] = {};
  uint32_t record_bytes[myl::kNumSections + 1] = {};
  MYOFACE_RETURN_IF_ERROR(CheckHeader(h, size, counts, record_bytes));
  const uint32_t crc = Crc32Of(bytes + myl::kCrcStart, size - myl::kCrcStart);
  if (crc != h.crc32) return Corrupt("header: CRC-32 is %08x, the data gives %08x", h.crc32, crc);

  myl::SectionEntry sections[myl::kNumSections];
  std::memcpy(sections, bytes + myl::kHeaderBytes, sizeof sections);
  const unsigned char* at[myl::kNumSections + 1] = {};
  uint64_t prev_end = table_end;
  for (uint32_t s = 0; s < myl::kNumSections; ++s) {
    const myl::SectionEntry& e = sections[s];
    const uint32_t id = s + 1;
    const char* name = myl::kSectionNames[id];
    if (e.id != id)
      return Corrupt("section table: entry %u has id %u, expected %u (%s)", s, e.id, id, name);
    if (e.offset % myl::kSectionAlign != 0)
      return Corrupt("section %s: offset %u is not a multiple of %u", name, e.offset,
                     myl::kSectionAlign);
    if (e.offset < prev_end)
      return Corrupt("section %s: offset %u overlaps what precedes it (ends at %llu)", name,
                     e.offset, static_cast<unsigned long long>(prev_end));
    if (e.count != counts[id])
      return Corrupt("section %s: count %u, the header's sizes give %llu", name, e.count,
                     static_cast<unsigned long long>(counts[id]));
    if (uint64_t{e.count} * record_bytes[id] != e.size)
      return Corrupt("section %s: size %u is not count %u x %u-byte records", name, e.size, e.count,
                     record_bytes[id]);
    const uint64_t end = uint64_t{e.offset} + e.size;
    if (end > size)
      return Corrupt("section %s: ends at %llu, past the file's %zu bytes", name,
                     static_cast<unsigned long long>(end), size);
    at[id] = bytes + e.offset;
    prev_end = end;
  }

  const uint32_t p = h.num_points, f = h.features_per_level;
  const auto* mean = reinterpret_cast<const float*>(at[myl::kMeanShape]);
  if (!AllFinite(mean, counts[myl::kMeanShape]))
    return Corrupt("section mean_shape: non-finite value");
  const auto* anchors = reinterpret_cast<const uint16_t*>(at[myl::kAnchors]);
  for (uint64_t i = 0; i < counts[myl::kAnchors]; ++i)
    if (anchors[i] >= p)
      return Corrupt("section anchors: entry %llu: point %u >= %u points",
                     static_cast<unsigned long long>(i), anchors[i], p);
  const auto* deltas = reinterpret_cast<const float*>(at[myl::kDeltas]);
  if (!AllFinite(deltas, counts[myl::kDeltas])) return Corrupt("section deltas: non-finite value");
  const auto* splits = reinterpret_cast<const myl::Split*>(at[myl::kSplits]);
  for (uint64_t i = 0; i < counts[myl::kSplits]; ++i) {
    const myl::Split& sp = splits[i];
    if (sp.idx1 >= f || sp.idx2 >= f)
      return Corrupt("section splits: node %llu: feature %u/%u >= %u features",
                     static_cast<unsigned long long>(i), sp.idx1, sp.idx2, f);
    if (sp.thresh < -256 || sp.thresh > 255 || sp.zero != 0)
      return Corrupt("section splits: node %llu: threshold %d outside -256..255 or padding not 0",
                     static_cast<unsigned long long>(i), sp.thresh);
  }
  const auto* scales = reinterpret_cast<const float*>(at[myl::kLeafScales]);
  for (uint64_t i = 0; i < counts[myl::kLeafScales]; ++i)
    if (!std::isfinite(scales[i]) || scales[i] < 0)
      return Corrupt("section leaf_scales: tree %llu: scale %g", static_cast<unsigned long long>(i),
                     scales[i]);
  if (h.leaf_encoding == myl::kLeafInt8) {
    // -128 is never written (the range is symmetric): seeing it means a corrupt file.
    const auto* q = reinterpret_cast<const int8_t*>(at[myl::kLeaves]);
    for (uint64_t i = 0; i < counts[myl::kLeaves]; ++i)
      if (q[i] == -128)
        return Corrupt("section leaves: value %llu is -128", static_cast<unsigned long long>(i));
  } else {
    const auto* q = reinterpret_cast<const int16_t*>(at[myl::kLeaves]);
    for (uint64_t i = 0; i < counts[myl::kLeaves]; ++i)
      if (q[i] == -32768)
        return Corrupt("section leaves: value %llu is -32768", static_cast<unsigned long long>(i));
  }

  out->num_points = static_cast<int>(p);
  out->num_levels = static_cast<int>(h.num_levels);
  out->trees_per_level = static_cast<int>(h.trees_per_level);
  out->tree_depth = static_cast<int>(h.tree_depth);
  out->features_per_level = static_cast<int>(f);
  out->leaf_bits = h.leaf_encoding == myl::kLeafInt8 ? 8 : 16;
  out->mean_shape = mean;
  out->anchors = anchors;
  out->deltas = deltas;
  out->splits = reinterpret_cast<const ShapeSplit*>(splits);
  out->leaf_scales = scales;
  out->leaves = at[myl::kLeaves];
  out->file_bytes = size;
  return Status::Ok();
}

namespace {

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<FILE, FileCloser>;

Status OpenSized(const char* path, File* file, std::size_t* size, myl::Header* header) {
  file->reset(std::fopen(path, "rb"));
  if (!*file) return Status::Error(StatusCode::kNotFound, "landmark model %s: cannot open", path);
  if (std::fseek(file->get(), 0, SEEK_END) != 0)
    return Status::Error(StatusCode::kIoError, "landmark model %s: cannot seek", path);
  const long end = std::ftell(file->get());
  if (end < 0 || std::fseek(file->get(), 0, SEEK_SET) != 0)
    return Status::Error(StatusCode::kIoError, "landmark model %s: cannot seek", path);
  *size = static_cast<std::size_t>(end);
  if (*size < sizeof *header || std::fread(header, sizeof *header, 1, file->get()) != 1)
    return Status::Error(StatusCode::kCorrupt,
                         "landmark model %s: .myl: %zu bytes, shorter than a header", path, *size);
  if (std::memcmp(header->magic, myl::kMagic, 4) != 0)
    return Status::Error(StatusCode::kCorrupt, "landmark model %s: not a .myl file (magic)", path);
  return Status::Ok();
}

}  // namespace

bool IsShapeModelFile(const char* path) {
  File f(std::fopen(path, "rb"));
  char magic[4];
  return f && std::fread(magic, 4, 1, f.get()) == 1 && std::memcmp(magic, myl::kMagic, 4) == 0;
}

Status ShapeModelFileArenaBytes(const char* path, std::size_t* bytes) {
  *bytes = 0;
  File file;
  std::size_t size = 0;
  myl::Header h;
  MYOFACE_RETURN_IF_ERROR(OpenSized(path, &file, &size, &h));
  if (h.num_points > myl::kMaxPoints || h.features_per_level > myl::kMaxFeaturesPerLevel)
    return Status::Error(StatusCode::kCorrupt,
                         "landmark model %s: .myl: header counts out of range", path);
  *bytes = Arena::AlignUp(sizeof(ShapeModel), myl::kSectionAlign) +
           Arena::AlignUp(size, myl::kSectionAlign) +
           ShapePredictor::ScratchBytes(static_cast<int>(h.num_points),
                                        static_cast<int>(h.features_per_level)) +
           (myl::kSectionAlign - 1);
  return Status::Ok();
}

Status LoadShapeModelFile(const char* path, Arena* arena, const ShapeModel** out) {
  *out = nullptr;
  if (arena == nullptr) return Status::Error(StatusCode::kInvalidArgument, ".myl: arena is null");
  File file;
  std::size_t size = 0;
  myl::Header h;
  MYOFACE_RETURN_IF_ERROR(OpenSized(path, &file, &size, &h));
  const std::size_t mark = arena->used();
  void* model_mem = nullptr;
  void* blob = nullptr;
  Status st = arena->Allocate(sizeof(ShapeModel), myl::kSectionAlign, &model_mem);
  if (st.ok()) st = arena->Allocate(size, myl::kSectionAlign, &blob);
  if (!st.ok()) {
    arena->RewindTo(mark);
    return Status::Error(st.code(), "landmark model %s: %s", path, st.message());
  }
  std::rewind(file.get());
  if (std::fread(blob, 1, size, file.get()) != size) {
    arena->RewindTo(mark);
    return Status::Error(StatusCode::kIoError, "landmark model %s: read failed", path);
  }
  auto* model = new (model_mem) ShapeModel();
  st = BindShapeModel(blob, size, model);
  if (!st.ok()) {
    arena->RewindTo(mark);
    return Status::Error(st.code(), "landmark model %s: %s", path, st.message());
  }
  *out = model;
  return Status::Ok();
}

}  // namespace myoface::platform
