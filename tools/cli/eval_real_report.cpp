#include "eval_real_report.h"

#include <algorithm>
#include <cstdio>

namespace myoface::cli::eval_real {

namespace {

float Median(std::vector<float> v) {
  if (v.empty()) return 0.0f;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
}

struct Firing {
  int muscle;
  float rate, mean;
};

std::vector<Firing> FiringOf(const Evaluator& ev, const ModeResult& r, int c) {
  std::vector<Firing> out;
  for (int m : ev.PrototypeMuscles(c)) {
    int fired = 0;
    double sum = 0.0;
    for (const auto& n : r.normalised[c]) {
      fired += n[m] >= ev.fire();
      sum += n[m];
    }
    const size_t count = r.normalised[c].size();
    out.push_back({m, count ? static_cast<float>(fired) / count : 0.0f,
                   count ? static_cast<float>(sum / count) : 0.0f});
  }
  return out;
}

}  // namespace

ModeResult Aggregate(const std::string& mode, const std::vector<Photo>& photos,
                     const std::vector<PhotoResult>& results) {
  ModeResult r;
  r.mode = mode;
  for (size_t i = 0; i < photos.size(); ++i) {
    if (photos[i].synthetic) continue;
    const int label = ClassIndex(photos[i].expression);
    const PhotoResult& p = results[i];
    ++r.photos;
    r.neutral_photos += label == 0;
    r.confusion[label][p.predicted]++;
    if (!p.solved) {
      ++r.unsolved;
      continue;
    }
    r.correct += p.predicted == label;
    if (label == 0) r.neutral_correct += p.predicted == 0;
    r.true_weight[label].push_back(p.label_weight);
    if (p.predicted == label) r.right_weight[label].push_back(p.top_weight);
    r.normalised[label].push_back(p.normalised);
  }
  return r;
}

void PrintMode(const Evaluator& ev, const ModeResult& r) {
  std::printf("== %s: top-1 %d/%d = %.1f %%, neutral photos read neutral %d/%d = %.1f %%%s\n",
              r.mode.c_str(), r.correct, r.photos, 100.0 * r.correct / r.photos, r.neutral_correct,
              r.neutral_photos,
              r.neutral_photos ? 100.0 * r.neutral_correct / r.neutral_photos : 0.0,
              r.unsolved ? " (some photos unsolved)" : "");
  std::printf("%-10s", "label\\read");
  for (int c = 0; c < kNumClasses; ++c) std::printf(" %5.5s", kClasses[c]);
  std::printf(" %5s %8s %8s\n", "other", "w(label)", "w(right)");
  for (int c = 0; c < kNumClasses; ++c) {
    std::printf("%-10s", kClasses[c]);
    for (int p = 0; p <= kNumClasses; ++p) std::printf(" %5d", r.confusion[c][p]);
    std::printf(" %8.2f %8.2f\n", static_cast<double>(Median(r.true_weight[c])),
                static_cast<double>(Median(r.right_weight[c])));
  }
  std::printf(
      "w(label): median weight of the labelled expression; w(right): median weight of the "
      "class read, over the photos read right\n");
  std::printf(
      "prototype muscles: share of the expression's photos with contraction >= %.0f %% "
      "of range, and mean %% of range\n",
      100.0 * ev.fire());
  for (int c = 1; c < kNumClasses; ++c) {
    std::printf("  %-10s", kClasses[c]);
    for (const Firing& f : FiringOf(ev, r, c)) {
      std::printf(" %s %.0f%%/%.0f", ev.rig().muscle(f.muscle).name, 100.0 * f.rate,
                  100.0 * f.mean);
    }
    std::printf("\n");
  }
  std::printf("\n");
}

Json ModeJson(const Evaluator& ev, const ModeResult& r) {
  Json j;
  j["mode"] = r.mode;
  j["photos"] = r.photos;
  j["top1"] = static_cast<double>(r.correct) / r.photos;
  j["neutral_photos"] = r.neutral_photos;
  j["neutral_read_neutral"] =
      r.neutral_photos ? static_cast<double>(r.neutral_correct) / r.neutral_photos : 0.0;
  j["unsolved"] = r.unsolved;
  Json confusion = Json::object();
  Json weight = Json::object();
  Json right_weight = Json::object();
  Json firing = Json::object();
  for (int c = 0; c < kNumClasses; ++c) {
    Json row = Json::object();
    for (int p = 0; p < kNumClasses; ++p) row[kClasses[p]] = r.confusion[c][p];
    row["other"] = r.confusion[c][kNumClasses];
    confusion[kClasses[c]] = row;
    weight[kClasses[c]] = Median(r.true_weight[c]);
    right_weight[kClasses[c]] = Median(r.right_weight[c]);
    if (c == 0) continue;
    Json muscles = Json::object();
    for (const Firing& f : FiringOf(ev, r, c)) {
      muscles[ev.rig().muscle(f.muscle).name] = {{"fires", f.rate}, {"mean", f.mean}};
    }
    firing[kClasses[c]] = muscles;
  }
  j["confusion"] = confusion;
  j["median_label_weight"] = weight;
  j["median_weight_read_right"] = right_weight;
  j["firing"] = firing;
  return j;
}

}  // namespace myoface::cli::eval_real
