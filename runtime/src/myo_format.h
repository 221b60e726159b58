#pragma once
// The compiled rig layout (.myo), shared by the compiler and the loader. Internal: the
// public contract is docs/model-format.md, "Compiled form (.myo)".
//
//   header (32 bytes) | section table (16 bytes x count) | sections, each 16-byte aligned
//
// All integers and floats are little-endian; records are the structs of rig.h verbatim.
#include <cstdint>

#include "myoface/runtime/rig.h"

namespace myoface::myo {

constexpr char kMagic[4] = {'M', 'Y', 'O', 'F'};
constexpr uint32_t kHeaderBytes = 32;
constexpr uint32_t kSectionEntryBytes = 16;
constexpr uint32_t kSectionAlign = 16;
/// The CRC covers everything from this offset (just after the CRC field) to total_size.
constexpr uint32_t kCrcStart = 16;
/// Largest blob accepted (offsets are 32-bit).
constexpr uint64_t kMaxBlobBytes = 0xFFFFFFF0u;

/// Header, at offset 0.
struct Header {
  char magic[4];           ///< "MYOF"
  uint32_t version;        ///< kMyoFormatVersion
  uint32_t total_size;     ///< bytes of the whole blob
  uint32_t crc32;          ///< CRC-32 of bytes [kCrcStart, total_size)
  uint32_t header_bytes;   ///< kHeaderBytes
  uint32_t section_count;  ///< kNumSections
  uint32_t flags;          ///< 0
  uint32_t reserved;       ///< 0
};
static_assert(sizeof(Header) == kHeaderBytes, "header layout");

/// One section table entry.
struct SectionEntry {
  uint32_t id;      ///< SectionId
  uint32_t offset;  ///< from the start of the blob, multiple of kSectionAlign
  uint32_t size;    ///< bytes (= count * record size)
  uint32_t count;   ///< records
};
static_assert(sizeof(SectionEntry) == kSectionEntryBytes, "section entry layout");

/// Section ids, in the order they appear (the loader requires this order).
enum SectionId : uint32_t {
  kInfo = 1,                    ///< RigInfoRecord x 1
  kVertices = 2,                ///< float[3] x V
  kTriangles = 3,               ///< uint32[3] x T
  kMuscles = 4,                 ///< RigMuscle x M
  kGroupWeights = 5,            ///< VertexWeight x G (per-muscle group lists, concatenated)
  kFeaturePoints = 6,           ///< RigFeaturePoint x F
  kExpressions = 7,             ///< RigExpression x E
  kExpressionContractions = 8,  ///< float x (E*M), row-major by expression
  kInfluence = 9,               ///< InfluenceEntry x N (per-muscle tables, concatenated)
  kRotationWeights = 10,        ///< VertexWeight x R (per rotation muscle, concatenated)
};
constexpr uint32_t kNumSections = 10;

/// Section kInfo.
struct RigInfoRecord {
  char name[kMaxNameBytes];
  char units[kMaxUnitsBytes];
};

/// Record size of each section, indexed by id (0 unused).
constexpr uint32_t kRecordBytes[kNumSections + 1] = {
    0,
    sizeof(RigInfoRecord),
    3 * sizeof(float),
    3 * sizeof(uint32_t),
    sizeof(RigMuscle),
    sizeof(VertexWeight),
    sizeof(RigFeaturePoint),
    sizeof(RigExpression),
    sizeof(float),
    sizeof(InfluenceEntry),
    sizeof(VertexWeight),
};

/// Section names for messages.
constexpr const char* kSectionNames[kNumSections + 1] = {"?",
                                                         "info",
                                                         "vertices",
                                                         "triangles",
                                                         "muscles",
                                                         "group_weights",
                                                         "feature_points",
                                                         "expressions",
                                                         "expression_contractions",
                                                         "influence",
                                                         "rotation_weights"};

}  // namespace myoface::myo

namespace myoface::myo {
// The file layout is these structs' layout; pin it so a compiler change cannot alter it.
static_assert(sizeof(MuscleParams) == 116, "MuscleParams is a file record");
static_assert(sizeof(RigMuscle) == 232, "RigMuscle is a file record");
static_assert(sizeof(RigFeaturePoint) == 68, "RigFeaturePoint is a file record");
static_assert(sizeof(RigExpression) == 48, "RigExpression is a file record");
static_assert(sizeof(RigInfoRecord) == 64, "RigInfoRecord is a file record");
}  // namespace myoface::myo
