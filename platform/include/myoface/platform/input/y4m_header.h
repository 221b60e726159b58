#pragma once
// Y4mHeader: the stream header of a YUV4MPEG2 file ("YUV4MPEG2 W640 H480 F30:1 Ip A1:1
// C420jpeg\n"), parsed and validated separately from file reading so it can be tested on
// strings.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"

namespace myoface::platform {

/// Chroma layouts of a Y4M stream that this reader understands (8-bit only).
enum class Y4mChroma {
  kMono,  ///< "mono", "Cmono": luma only.
  k420,   ///< "420", "420jpeg", "420paldv", "420mpeg2" (the default when no C tag).
  k422,   ///< "422".
  k444,   ///< "444".
};

/// The parsed stream header.
struct Y4mHeader {
  int width = 0;
  int height = 0;
  int fps_num = 0;  ///< Frame rate numerator (0 when absent: treat as unknown).
  int fps_den = 0;
  Y4mChroma chroma = Y4mChroma::k420;
  /// Bytes of one frame's pixel data (luma + both chroma planes), after the FRAME line.
  size_t frame_bytes() const;
  /// Bytes of the luma plane (width * height): the gray view.
  size_t luma_bytes() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
};

/// Parses one header line (without or with its trailing '\n'). `name` is used in errors.
/// Rejects interlaced streams, high bit depths and unknown chroma tags with a message that
/// names the tag.
Status ParseY4mHeader(const char* line, size_t length, const char* name, Y4mHeader* out);

}  // namespace myoface::platform
