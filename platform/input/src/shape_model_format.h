#pragma once
// The compact landmark model layout (.myl), shared by the compiler and the loader.
// Internal: the public contract is docs/model-format.md, "Compact landmark model (.myl)".
//
//   header (64 bytes) | section table (16 bytes x kNumSections) | sections, 16-byte aligned
//
// Little-endian throughout. The cascade is dlib's shape_predictor (an ensemble of
// regression trees, Kazemi & Sullivan 2014) with every tree complete to one depth, the same
// number of trees and feature pixels in every level, split thresholds as integers (the
// features are 8-bit pixel differences) and leaves quantised with one scale per tree.
#include <cstdint>

namespace myoface::platform::myl {

constexpr char kMagic[4] = {'M', 'Y', 'L', 'M'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kHeaderBytes = 64;
constexpr uint32_t kSectionEntryBytes = 16;
constexpr uint32_t kSectionAlign = 16;
/// The CRC-32 covers everything from this offset (just after the CRC field) to total_size.
constexpr uint32_t kCrcStart = 16;

/// How leaf values are stored: value = scale[tree] * q.
enum LeafEncoding : uint32_t {
  kLeafInt8 = 1,   ///< int8 q, |q| <= 127
  kLeafInt16 = 2,  ///< int16 q, |q| <= 32767
};

/// Header, at offset 0.
struct Header {
  char magic[4];                ///< "MYLM"
  uint32_t version;             ///< kVersion
  uint32_t total_size;          ///< bytes of the whole file
  uint32_t crc32;               ///< CRC-32 (zlib) of bytes [kCrcStart, total_size)
  uint32_t header_bytes;        ///< kHeaderBytes
  uint32_t section_count;       ///< kNumSections
  uint32_t num_points;          ///< landmarks (68 for iBUG-68)
  uint32_t num_levels;          ///< cascade levels
  uint32_t trees_per_level;     ///< trees in every level
  uint32_t tree_depth;          ///< splits on every root-to-leaf path
  uint32_t features_per_level;  ///< feature pixels sampled in every level
  uint32_t leaf_encoding;       ///< LeafEncoding
  uint32_t flags;               ///< 0
  uint32_t reserved[3];         ///< 0
};
static_assert(sizeof(Header) == kHeaderBytes, "header layout");

/// One section table entry.
struct SectionEntry {
  uint32_t id;      ///< SectionId
  uint32_t offset;  ///< from the start of the file, multiple of kSectionAlign
  uint32_t size;    ///< bytes (= count * record size)
  uint32_t count;   ///< records
};
static_assert(sizeof(SectionEntry) == kSectionEntryBytes, "section entry layout");

/// One split node: go left when pixel[idx1] - pixel[idx2] > thresh. dlib compares the
/// float difference of two 8-bit pixels with a float threshold; for an integer difference
/// d, d > t holds exactly when d > floor(t), so the compiler stores floor(t) clamped to
/// [-256, 255] and the comparison is exact.
struct Split {
  uint16_t idx1;
  uint16_t idx2;
  int16_t thresh;
  uint16_t zero;  ///< 0
};
static_assert(sizeof(Split) == 8, "split layout");

/// Section ids, in the order they appear (the loader requires this order).
enum SectionId : uint32_t {
  kMeanShape = 1,   ///< float x 2P: the initial shape, (x, y) per point, box-normalised
  kAnchors = 2,     ///< uint16 x L*F: the landmark each feature pixel is anchored to
  kDeltas = 3,      ///< float x 2*L*F: the feature pixel's offset from its anchor
  kSplits = 4,      ///< Split x L*T*(2^D - 1): each tree's nodes, breadth first
  kLeafScales = 5,  ///< float x L*T: the scale of each tree's quantised leaves
  kLeaves = 6,      ///< int8/int16 x L*T*2^D*2P: each tree's leaves, each a shape delta
};
constexpr uint32_t kNumSections = 6;

/// Section names for messages, indexed by id (0 unused).
constexpr const char* kSectionNames[kNumSections + 1] = {
    "", "mean_shape", "anchors", "deltas", "splits", "leaf_scales", "leaves"};

/// Limits the loader enforces (uint16 feature indices and anchors; sizes a board can hold).
constexpr uint32_t kMaxPoints = 256;
constexpr uint32_t kMaxLevels = 64;
constexpr uint32_t kMaxTreesPerLevel = 4096;
constexpr uint32_t kMaxTreeDepth = 10;
constexpr uint32_t kMaxFeaturesPerLevel = 4096;

}  // namespace myoface::platform::myl
