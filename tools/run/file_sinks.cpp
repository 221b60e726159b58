#include "file_sinks.h"

#include <cstring>
#include <string>

#include "myoface/core/ibug68.h"
#include "myoface/platform/sinks/csv_record_writer.h"
#include "myoface/platform/sinks/fap_writer.h"
#include "myoface/platform/sinks/landmark_csv_writer.h"

namespace myoface::run {

uint64_t AddFileSinks(const RunOptions& opts, const Rig& rig, const StreamNames& names,
                      sinks::LogFn log, void* log_ctx,
                      std::vector<std::unique_ptr<FrameSink>>* out) {
  uint64_t open_failures = 0;
  auto fail = [&](const char* what, const std::string& path, const Status& st) {
    ++open_failures;
    const std::string msg = std::string(what) + " " + path + " disabled: " + st.message();
    if (log) log(log_ctx, msg.c_str());
  };
  if (!opts.record_csv.empty()) {
    auto csv = std::make_unique<sinks::CsvRecordWriter>();
    Status st = csv->Open(opts.record_csv.c_str(), names, log, log_ctx);
    if (st.ok()) {
      out->push_back(std::move(csv));
    } else {
      fail("--record", opts.record_csv, st);
    }
  }
  if (!opts.record_landmarks.empty()) {
    auto lm = std::make_unique<sinks::LandmarkCsvWriter>();
    Status st = lm->Open(opts.record_landmarks.c_str(), kIbugPoints, log, log_ctx);
    if (st.ok()) {
      out->push_back(std::move(lm));
    } else {
      fail("--record-landmarks", opts.record_landmarks, st);
    }
  }
  if (!opts.fap.empty()) {
    // FAPU from the rig's MPEG-4 FDP feature points; the neutral 68 points are the
    // reference the FAP displacements are measured from (the writer copies them).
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
    float neutral_points3d[kNum3dLandmarks * 3] = {};
    for (int k = 0; k < rig.num_feature_points(); ++k) {
      const RigFeaturePoint& fp = rig.feature_point(k);
      if (fp.ibug >= 0 && fp.ibug < kNum3dLandmarks)
        std::memcpy(neutral_points3d + fp.ibug * 3,
                    rig.neutral_xyz() + static_cast<std::size_t>(fp.vertex) * 3, 3 * sizeof(float));
    }
    cfg.neutral_points3d = neutral_points3d;
    if (!missing.empty()) {
      fail("--fap", opts.fap,
           Status::Error(StatusCode::kNotFound, "rig '%s' lacks the FDP points %s", rig.name(),
                         missing.c_str()));
    } else {
      auto fap = std::make_unique<sinks::FapWriter>();
      Status st = fap->Open(opts.fap.c_str(), cfg, log, log_ctx);
      if (st.ok()) {
        out->push_back(std::move(fap));
      } else {
        fail("--fap", opts.fap, st);
      }
    }
  }
  return open_failures;
}

}  // namespace myoface::run
