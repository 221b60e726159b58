#pragma once
// The one declaration of every `myoface run` option: its command-line name, its TOML key,
// its type, its range or choices, and its help text. Everything that reads options is
// driven by this table (run_option_schema.cpp): the CLI11 set-up, the TOML reader, the
// precedence (command line over file over default), the range checks of
// ValidateRunOptions and `--check-config`. The defaults are RunOptions' own, which take
// theirs from the library structs (run_options.h); a test walks the table.
//
// Not in the table, because they are not one value: --config (the file itself),
// --udp/--protocol and [[udp]] (a list of destinations), --check-config (an action).
#include <cstddef>
#include <string>

#include "myoface/core/status.h"
#include "run_options.h"

namespace myoface::run {

enum class OptionKind {
  kString,  ///< std::string.
  kInt,     ///< int within [lo, hi].
  kLong,    ///< long within [lo, hi].
  kFloat,   ///< float within [lo, hi] (settings the library keeps as float).
  kDouble,  ///< double within [lo, hi].
  kFlag,    ///< bool: a flag on the command line, a boolean in the file.
  kOnOff,   ///< bool: "on" | "off" on the command line, a boolean in the file.
  kChoice,  ///< An enum: one of `choices` (by name) on the command line and in the file.
};

struct OptionSpec {
  const char*
      cli;  ///< "--width" (with aliases: "--landmark-model,--dlib-model"); null = file only.
  const char* key;  ///< "input.width"; null = command line only.
  OptionKind kind;
  double lo, hi;  ///< Numeric range, inclusive (kInt, kLong, kFloat, kDouble).
  /// kChoice: the names, null-terminated; the enum's value is the name's index.
  const char* const* choices;
  const char* help;
  const char* group;  ///< CLI11 option group ("input"), or null.
  /// Where the value lives in a RunOptions (the pointee's type follows `kind`; kChoice
  /// goes through get_choice/set_choice).
  void* (*field)(RunOptions&);
  int (*get_choice)(const RunOptions&);
  void (*set_choice)(RunOptions&, int);
};

/// The table, in the order `--help` lists the options.
const OptionSpec* RunOptionSchema(std::size_t* count);

/// The row whose TOML key is `key` ("solver.beta"), or null.
const OptionSpec* FindOptionSpec(const char* key);

/// The first command-line name of a spec ("--landmark-model" of "--landmark-model,--dlib-model").
std::string PrimaryCliName(const OptionSpec& spec);

/// Copies the value of `spec` from `from` to `to`.
void CopyOption(const OptionSpec& spec, const RunOptions& from, RunOptions* to);

/// The value of `spec` in `o`, as the command line would spell it ("640", "on", "lsq").
std::string FormatOption(const OptionSpec& spec, const RunOptions& o);

/// Checks the value of `spec` in `o` against its range; the message names the key and
/// the option ("input.width (--width) = 9: must be 16..8192").
Status CheckOptionRange(const OptionSpec& spec, const RunOptions& o);

}  // namespace myoface::run
