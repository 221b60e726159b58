#pragma once
// FapWriter: `myoface run --fap out.fap`, an MPEG-4 facial animation parameter stream in
// the ASCII FAP file format:
//   2.1 <name> <frame rate> <number of frames>
//   then per frame: a mask line of 68 0/1 flags (FAP 1..68), and a values line: the
//   frame number followed by the integer value of every FAP whose flag is 1.
// Values are in FAP units (FAPU) derived from the rig's FDP points. Which FAPs are
// derived and how: docs/protocol.md ("FAP file").
#include <cstddef>

#include "myoface/platform/sinks/record_file.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/stream_frame.h"

namespace myoface::sinks {

/// Number of FAPs in MPEG-4 (1 viseme, 2 expression, 3..68 low-level).
constexpr int kNumFaps = 68;

/// The FDP feature points the FAP units come from: positions on the neutral rig, model
/// coordinates (x right = subject's left, y up, z towards the viewer).
struct FdpPoints {
  float p3_1[3] = {};   ///< Left upper eyelid, middle.
  float p3_3[3] = {};   ///< Left lower eyelid, middle.
  float p3_5[3] = {};   ///< Left pupil.
  float p3_6[3] = {};   ///< Right pupil.
  float p9_15[3] = {};  ///< Nose bridge bottom (between the nostrils' top).
  float p2_2[3] = {};   ///< Upper inner lip, middle.
  float p8_3[3] = {};   ///< Left outer lip corner.
  float p8_4[3] = {};   ///< Right outer lip corner.
  float p2_1[3] = {};   ///< Chin bottom.
};

/// FAP units, model units per unit (each is 1/1024 of a neutral-face distance).
struct FapUnits {
  float es = 0;     ///< Eye separation |3.5.x - 3.6.x| / 1024.
  float ens = 0;    ///< Eye - nose separation |3.5.y - 9.15.y| / 1024.
  float mns = 0;    ///< Mouth - nose separation |9.15.y - 2.2.y| / 1024.
  float mw = 0;     ///< Mouth width |8.3.x - 8.4.x| / 1024.
  float irisd = 0;  ///< Iris diameter |3.1.y - 3.3.y| / 1024.
  static constexpr double kAngleUnitRad = 1e-5;  ///< AU for rotations.
};

/// Computes the units; fails naming the first distance that is zero or not finite.
Status FapUnitsFromFdp(const FdpPoints& fdp, FapUnits* out);

/// Configuration of the FAP stream.
struct FapConfig {
  const char* name = "myoface";  ///< Sequence name in the header (no spaces).
  float frame_rate = 30.0f;
  FdpPoints fdp;
  /// Optional: the neutral rig's 68 iBUG points (xyz[k*3+a], same frame as
  /// StreamFrame::points3d_model). With them and per-frame 3D points the lip, brow,
  /// eyelid and jaw FAPs are measured on the deformed rig; without, only head rotation
  /// and the eyelid closure (from FaceState) are written.
  const float* neutral_points3d = nullptr;
};

/// Writer of the .fap file.
class FapWriter final : public FrameSink {
 public:
  Status Open(const char* path, const FapConfig& config, LogFn log = LogToStderr,
              void* log_ctx = nullptr);
  /// Appends one frame (mask + values). Invalid frames get an all-zero mask.
  void Write(const StreamFrame& frame);
  Status Flush() override;
  /// Rewrites the header's frame count, flushes, closes.
  Status Close() override;

  // FrameSink: Write() per frame.
  const char* name() const override { return "fap"; }
  SinkKind kind() const override { return SinkKind::kFile; }
  Status Consume(const StreamFrame& frame) override;
  SinkCounters counters() const override;
  void PrintSummary(std::FILE* out) const override;

  /// Computes one frame's FAPs: mask[i] / value[i] for FAP i+1.
  void ComputeFaps(const StreamFrame& frame, bool mask[kNumFaps], int value[kNumFaps]) const;

  const RecordStats& stats() const { return file_.stats(); }
  uint64_t frames() const { return frames_; }
  const FapUnits& units() const { return units_; }

 private:
  FapConfig config_;
  FapUnits units_;
  float neutral_[kNum3dLandmarks * 3] = {};
  bool have_neutral_ = false;
  char name_[64] = {};
  uint64_t frames_ = 0;
  std::size_t header_count_offset_ = 0;
  char line_[kNumFaps * 16 + 64];  // one frame: the mask line and the values line
  RecordFile file_;
};

}  // namespace myoface::sinks
