#pragma once
// A check in front of toml++ for a config's key depth: toml++ (3.x, Debian 12) parses a
// dotted key (`a.b.c = 1`, `[a.b.c]`) recursively, one stack frame per component, so a
// file with ~40 000 components overflowed the stack (SIGSEGV, `--check-config` too).
// This counts the components of every key outside strings and comments before toml++
// sees the text.
#include <string>

#include "myoface/core/status.h"

namespace myoface::run {

/// Most dotted components in one TOML key: our keys have two ("input.camera").
constexpr int kMaxTomlKeyComponents = 16;

/// Most bytes of a config file read (checked by fstat before reading): ours are ~2 KB.
constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;

/// kParseError naming `path` and the line when a key has more than kMaxTomlKeyComponents
/// components; Ok otherwise (toml++ then judges the syntax).
Status CheckTomlKeyDepth(const std::string& text, const std::string& path);

}  // namespace myoface::run
