#pragma once
// The file outputs of `myoface run` (--record, --record-landmarks, --fap), built as
// FrameSinks from the options. A file that cannot be opened is reported, counted and left
// out, and the run goes on without it: a full SD card must not stop the UDP stream.
#include <cstdint>
#include <memory>
#include <vector>

#include "myoface/platform/sinks/record_file.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/rig.h"
#include "run_options.h"

namespace myoface::run {

/// Opens the files the options name and appends one sink per file to *out, in the order
/// record, record-landmarks, fap. `log`/`log_ctx` get every message of the files (each
/// one's first failure). Returns the number of files that could not be opened.
uint64_t AddFileSinks(const RunOptions& opts, const Rig& rig, const StreamNames& names,
                      sinks::LogFn log, void* log_ctx,
                      std::vector<std::unique_ptr<FrameSink>>* out);

}  // namespace myoface::run
