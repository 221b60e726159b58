#pragma once
// The process's count of C++ operator new calls (all threads), for `myoface bench`'s
// "allocations per frame". malloc() called directly (stb_image) is not counted.
#include <cstdint>

namespace myoface::cli {

/// operator new / new[] calls since the process started.
uint64_t NewCallsSoFar();

}  // namespace myoface::cli
