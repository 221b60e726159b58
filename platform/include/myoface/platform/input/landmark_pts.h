#pragma once
// iBUG .pts files (the 300-W annotation format):
//   version: 1
//   n_points:  68
//   {
//   x0 y0
//   ...
//   }
// Coordinates are read and written as they are in the file. Note that the 300-W
// annotations themselves count pixels from 1 (Matlab convention); pass
// `coordinate_offset = -1` to move them to myoface's 0-based pixel origin.
#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"

namespace myoface::platform {

/// Reads one .pts file into `out` (count = n_points, confidence 1, success = true).
/// `coordinate_offset` is added to every coordinate. Errors name the file and line.
Status ReadPts(const char* path, Landmarks* out, float coordinate_offset = 0.0f);

/// Writes `landmarks` as a .pts file (missing points cannot be expressed in .pts and are
/// an error). `coordinate_offset` is added to every coordinate written.
Status WritePts(const char* path, const Landmarks& landmarks, float coordinate_offset = 0.0f);

}  // namespace myoface::platform
