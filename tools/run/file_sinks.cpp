#include "file_sinks.h"

#include <cstring>
#include <string>

#include "myoface/platform/sinks/retarget.h"

namespace myoface::run {

void FileSinks::LogThunk(void* ctx, const char* line) {
  auto* self = static_cast<FileSinks*>(ctx);
  if (self->log_) self->log_(line);
}

void FileSinks::Init(const RunOptions& opts, const Rig& rig, const sinks::StreamNames& names,
                     Logger log) {
  log_ = std::move(log);
  auto fail = [&](const char* what, const std::string& path, const Status& st) {
    ++open_failures_;
    std::string msg = std::string(what) + " " + path + " disabled: " + st.message();
    if (log_) log_(msg.c_str());
  };
  if (!opts.record_csv.empty()) {
    csv_ = std::make_unique<sinks::CsvRecordWriter>();
    Status st = csv_->Open(opts.record_csv.c_str(), names, &FileSinks::LogThunk, this);
    if (!st.ok()) {
      fail("--record", opts.record_csv, st);
      csv_.reset();
    }
  }
  if (!opts.record_landmarks.empty()) {
    landmarks_ = std::make_unique<sinks::LandmarkCsvWriter>();
    Status st = landmarks_->Open(opts.record_landmarks.c_str(), 68, &FileSinks::LogThunk, this);
    if (!st.ok()) {
      fail("--record-landmarks", opts.record_landmarks, st);
      landmarks_.reset();
    }
  }
  if (!opts.fap.empty()) {
    // FAPU from the rig's MPEG-4 FDP feature points; the neutral 68 points are the
    // reference the FAP displacements are measured from.
    sinks::FapConfig cfg;
    cfg.frame_rate = static_cast<float>(opts.camera_fps);
    struct Slot {
      const char* label;
      float* dst;
    } slots[] = {{"3.1", cfg.fdp.p3_1}, {"3.3", cfg.fdp.p3_3},   {"3.5", cfg.fdp.p3_5},
                 {"3.6", cfg.fdp.p3_6}, {"9.15", cfg.fdp.p9_15}, {"2.2", cfg.fdp.p2_2},
                 {"8.3", cfg.fdp.p8_3}, {"8.4", cfg.fdp.p8_4},   {"2.1", cfg.fdp.p2_1}};
    std::string missing;
    for (const Slot& s : slots) {
      bool found = false;
      for (int k = 0; k < rig.num_feature_points() && !found; ++k) {
        const RigFeaturePoint& fp = rig.feature_point(k);
        if (std::strcmp(fp.fdp, s.label) == 0) {
          std::memcpy(s.dst, rig.neutral_xyz() + static_cast<std::size_t>(fp.vertex) * 3,
                      3 * sizeof(float));
          found = true;
        }
      }
      if (!found) missing += std::string(missing.empty() ? "" : ", ") + s.label;
    }
    for (int k = 0; k < rig.num_feature_points(); ++k) {
      const RigFeaturePoint& fp = rig.feature_point(k);
      if (fp.ibug >= 0 && fp.ibug < 68)
        std::memcpy(neutral_points3d_ + fp.ibug * 3,
                    rig.neutral_xyz() + static_cast<std::size_t>(fp.vertex) * 3, 3 * sizeof(float));
    }
    cfg.neutral_points3d = neutral_points3d_;
    if (!missing.empty()) {
      fail("--fap", opts.fap,
           Status::Error(StatusCode::kNotFound, "rig '%s' lacks the FDP points %s", rig.name(),
                         missing.c_str()));
    } else {
      fap_ = std::make_unique<sinks::FapWriter>();
      Status st = fap_->Open(opts.fap.c_str(), cfg, &FileSinks::LogThunk, this);
      if (!st.ok()) {
        fail("--fap", opts.fap, st);
        fap_.reset();
      }
    }
  }
}

void FileSinks::Write(const sinks::StreamFrame& frame, const Landmarks& landmarks) {
  if (csv_) csv_->Write(*frame.state, frame.receiver != nullptr ? frame.receiver->arkit : nullptr);
  if (landmarks_) landmarks_->Write(landmarks);
  if (fap_) fap_->Write(frame);
}

uint64_t FileSinks::errors() const {
  uint64_t e = open_failures_;
  if (csv_) e += csv_->stats().write_errors;
  if (landmarks_) e += landmarks_->stats().write_errors;
  if (fap_) e += fap_->stats().write_errors;
  return e;
}

void FileSinks::PrintSummary(std::FILE* out) const {
  auto line = [&](const char* what, uint64_t rows, const sinks::RecordStats& st) {
    std::fprintf(out, "%s: %llu rows, %llu bytes, %llu write errors\n", what,
                 static_cast<unsigned long long>(rows),
                 static_cast<unsigned long long>(st.bytes_written),
                 static_cast<unsigned long long>(st.write_errors));
  };
  if (csv_) line("record", csv_->rows(), csv_->stats());
  if (landmarks_) line("record-landmarks", landmarks_->rows(), landmarks_->stats());
  if (fap_) line("fap", fap_->frames(), fap_->stats());
}

void FileSinks::Close() {
  if (closed_) return;
  closed_ = true;
  if (csv_) csv_->Close();
  if (landmarks_) landmarks_->Close();
  if (fap_) fap_->Close();
}

FileSinks::~FileSinks() { Close(); }

}  // namespace myoface::run
