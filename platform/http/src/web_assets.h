#pragma once
// The live page's files, compiled into the binary at build time (web/: index.html and the
// app.js bundle esbuild makes from web/src with three.js from the npm registry), so the
// page works on a board with no internet and nothing to install beside the binary.
#include <cstddef>
#include <cstdint>

namespace myoface::http {

struct Asset {
  const uint8_t* data = nullptr;
  std::size_t size = 0;
};

Asset IndexHtml();
Asset AppJs();

}  // namespace myoface::http
