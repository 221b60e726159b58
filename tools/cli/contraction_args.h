#pragma once
// The pose options shared by `myoface deform` and `myoface render`:
//   --expression NAME                 start from one of the rig's expressions (else all 0)
//   --contractions name=value,...     then set these muscles
// One parser and one set of error messages for both commands. A message names what was
// wrong and lists the rig's valid names, so it needs no other option to be useful.
#include <string>
#include <vector>

#include "myoface/runtime/rig.h"

namespace myoface::cli {

/// Fills `c` [num_muscles] from `expression` (empty: zeros) and `contractions`
/// ("name=value,..."; empty: none; a trailing comma is allowed). Values are not clamped to
/// the muscles' ranges. On an unknown name, a malformed item or a non-finite value,
/// returns false with `*error` saying which; `c` is then unspecified.
bool PoseContractions(const Rig& rig, const std::string& expression,
                      const std::string& contractions, std::vector<float>* c, std::string* error);

}  // namespace myoface::cli
