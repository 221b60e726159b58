#pragma once
// Importer for the classic Parke–Waters "simple face" data (faceline.dat, index.dat,
// muscle.dat, expression-macros.dat). The format is described in
// ../shared/reference/waters-face/README.md; the data itself is never part of this repo.
#include <string>

#include "myoface/core/status.h"
#include "myoface/runtime/rig_source.h"

namespace myoface::rigc {

/// Reads the four files from `dir` into `out` (replacing its contents): the half face is
/// mirrored in x = 0 (mirrored triangles get reversed winding), vertices with identical
/// positions are welded, quads `a b c d` become triangles `a b c` + `a c d`, the muscles
/// become kind `geoface` (head = insertion, tail = attachment) with their file names, and
/// the expressions are kept with their names. Any malformed input (wrong counts, bad
/// numbers, indices out of range, truncation, unknown muscle names) gives a kParseError
/// naming the file and line. The result is checked with ValidateRigSource().
Status ImportWaters(const std::string& dir, RigSource* out);

}  // namespace myoface::rigc
