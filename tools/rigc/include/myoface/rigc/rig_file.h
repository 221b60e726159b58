#pragma once
// LoadedRig: a rig file (JSON source or compiled .myo) loaded for host tools — it owns
// the .myo bytes, the arena sized by RigArenaBytes() and the Rig view placed in it.
// This is the host-side convenience around the runtime's allocation-free LoadRig().
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_source.h"

namespace myoface::rigc {

/// Owns a compiled rig's bytes and the arena holding its loaded Rig view.
class LoadedRig {
 public:
  LoadedRig() = default;
  LoadedRig(const LoadedRig&) = delete;
  LoadedRig& operator=(const LoadedRig&) = delete;

  /// The loaded rig, or null before a successful load.
  const Rig* rig() const { return rig_; }
  /// The compiled .myo bytes the rig was loaded from.
  const std::vector<uint8_t>& blob() const { return blob_; }
  /// The rig in source form when it was loaded from JSON (empty otherwise).
  const RigSource& source() const { return source_; }
  /// Where the rig came from ("rig.json", "rig.myo", "built-in default rig ...").
  const std::string& origin() const { return origin_; }

 private:
  friend Status LoadRigBlob(std::vector<uint8_t> blob, const std::string& origin, LoadedRig* out);
  friend Status LoadRigFile(const std::string& path, LoadedRig* out);

  struct AlignedFree {
    void operator()(unsigned char* p) const;
  };
  std::vector<uint8_t> blob_;
  std::unique_ptr<unsigned char, AlignedFree> arena_buffer_;
  std::unique_ptr<Arena> arena_;
  const Rig* rig_ = nullptr;
  RigSource source_;
  std::string origin_;
};

/// Loads compiled .myo bytes: sizes an arena with RigArenaBytes() and calls LoadRig().
/// Errors are prefixed with `origin`.
Status LoadRigBlob(std::vector<uint8_t> blob, const std::string& origin, LoadedRig* out);

/// Loads a rig file for the command line: a `.json` file is read with LoadRigJson() and
/// compiled in memory (CompileRig), a `.myo` file is read as bytes; any other name is
/// recognised by content (a JSON document starts with '{').
Status LoadRigFile(const std::string& path, LoadedRig* out);

/// Largest rig file (.myo, rig JSON, OBJ mesh) read, checked with fstat before a byte is
/// read: the limits of rig.h (2^20 vertices, 2^21 triangles) fit in far less, and a board
/// has 1-2 GB for everything.
constexpr std::size_t kMaxRigFileBytes = std::size_t{256} << 20;

/// Reads a whole regular file of at most kMaxRigFileBytes into `out` (non-blocking open,
/// fstat checks first: see myoface/runtime/whole_file.h).
Status ReadFileBytes(const std::string& path, std::vector<uint8_t>* out);

/// Writes `size` bytes to `path` whole or not at all (WriteWholeFile; "-": standard output).
Status WriteFileBytes(const std::string& path, const void* data, size_t size);

}  // namespace myoface::rigc
