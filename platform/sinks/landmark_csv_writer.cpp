#include "myoface/platform/sinks/landmark_csv_writer.h"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace myoface::sinks {

Status LandmarkCsvWriter::Open(const char* path, int num_points, LogFn log, void* log_ctx) {
  if (num_points < 1 || num_points > kMaxLandmarks) {
    return Status::Error(StatusCode::kInvalidArgument, "landmark csv: %d points outside 1..%d",
                         num_points, kMaxLandmarks);
  }
  num_points_ = num_points;
  rows_ = 0;
  MYOFACE_RETURN_IF_ERROR(path != nullptr && std::strcmp(path, "-") == 0
                              ? file_.OpenStandardOutput("landmark csv", log, log_ctx)
                              : file_.Open(path, "landmark csv", log, log_ctx));
  std::size_t len = static_cast<std::size_t>(std::snprintf(row_, sizeof row_, "frame"));
  for (int k = 0; k < num_points_; ++k) {
    len += static_cast<std::size_t>(std::snprintf(row_ + len, sizeof row_ - len, ",x%d,y%d", k, k));
  }
  len += static_cast<std::size_t>(std::snprintf(row_ + len, sizeof row_ - len, "\n"));
  file_.Append(row_, len);
  return Status::Ok();
}

void LandmarkCsvWriter::Write(const Landmarks& lm) {
  // Worst case per point: ",-1234567.123,-1234567.123" < 32 bytes; kMaxRowBytes holds 128.
  std::size_t len = static_cast<std::size_t>(
      std::snprintf(row_, sizeof row_, "%llu", static_cast<unsigned long long>(lm.frame)));
  for (int k = 0; k < num_points_; ++k) {
    // 1e6: LandmarkCsvSource refuses larger coordinates (and with them the whole row).
    const bool present = lm.success && k < lm.count && std::isfinite(lm.x_px[k]) &&
                         std::isfinite(lm.y_px[k]) && std::fabs(lm.x_px[k]) < 1e6f &&
                         std::fabs(lm.y_px[k]) < 1e6f;
    int n = present
                ? std::snprintf(row_ + len, sizeof row_ - len, ",%.3f,%.3f",
                                static_cast<double>(lm.x_px[k]), static_cast<double>(lm.y_px[k]))
                : std::snprintf(row_ + len, sizeof row_ - len, ",,");
    len += static_cast<std::size_t>(n);
  }
  len += static_cast<std::size_t>(std::snprintf(row_ + len, sizeof row_ - len, "\n"));
  file_.Append(row_, len);
  ++rows_;
}

Status LandmarkCsvWriter::Close() { return file_.Close(); }

Status LandmarkCsvWriter::Flush() { return FlushRecord(&file_, name()); }

Status LandmarkCsvWriter::Consume(const StreamFrame& frame) {
  if (frame.landmarks == nullptr)
    return Status::Error(StatusCode::kInvalidArgument,
                         "record-landmarks: a frame without landmarks");
  Write(*frame.landmarks);
  return Status::Ok();
}

SinkCounters LandmarkCsvWriter::counters() const { return RecordCounters(rows_, file_.stats()); }

void LandmarkCsvWriter::PrintSummary(std::FILE* out) const {
  PrintRecordSummary(out, name(), rows_, file_.stats());
}

}  // namespace myoface::sinks
