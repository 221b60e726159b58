#pragma once
// Options that only qualify another: `--beta` does something only with `--smoothing on`,
// `--http-token` only with `--http`, `--rt-priority` only with `--threads 2`. One row per
// such option says what it needs (run_option_needs.cpp). `myoface run` refuses one given
// on the command line without what it needs (a usage error: the user asked for something
// that would not happen); a config file's value is only reported, because a service's
// file keeps the settings of a feature that is switched off (the shipped one keeps
// retry_max under on_source_loss, for instance).
#include <cstddef>

#include "run_option_schema.h"
#include "run_options.h"

namespace myoface::run {

struct OptionNeed {
  const char* key;    ///< The qualifying option's schema key ("solver.beta").
  const char* needs;  ///< What it needs, for messages ("--smoothing on (solver.smoothing)").
  bool (*met)(const RunOptions&);
};

/// The table.
const OptionNeed* RunOptionNeeds(std::size_t* count);

/// Whether `spec`'s value in `o` differs from RunOptions' default (it was set somewhere).
bool OptionIsSet(const OptionSpec& spec, const RunOptions& o);

}  // namespace myoface::run
