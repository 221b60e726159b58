#include "eval_real_synthetic_people.h"

#include <string>

namespace myoface::cli::eval_real {

namespace {

float Lcg(unsigned* seed) {  // fixed draws for a fixed seed: uniform in [0, 1)
  *seed = *seed * 1664525u + 1013904223u;
  return static_cast<float>(*seed >> 8) / 16777216.0f;
}

}  // namespace

void AddSyntheticPeople(const Evaluator& ev, int people, std::vector<Photo>* photos) {
  const myoface::SolverModel& m = ev.model();
  std::vector<float> xyz(3 * m.num_points), c(m.num_muscles);
  unsigned seed = 2026;
  constexpr float kPxPerUnit = 1.3f, kNoisePx = 0.5f;
  const float kIntensity[] = {0.35f, 0.65f, 1.0f};
  for (int p = 0; p < people; ++p) {
    const float brow_up = -2.0f + 5.0f * Lcg(&seed);      // mm
    const float mouth_scale = 0.9f + 0.15f * Lcg(&seed);  // width
    const float eye_scale = 0.95f + 0.1f * Lcg(&seed);
    const std::string subject = "synthetic" + std::to_string(p + 1);
    for (int cl = 0; cl < kNumClasses; ++cl) {
      const int e = cl == 0 ? -1 : ev.rig().FindExpression(kClasses[cl]);
      if (cl > 0 && e < 0) continue;
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < m.num_muscles; ++k) {
          c[k] = e < 0 ? 0.0f : kIntensity[i] * ev.rig().expression_contractions(e)[k];
        }
        m.evaluate(m.evaluate_ctx, c.data(), xyz.data(), nullptr);
        Photo ph;
        ph.file = subject + "_" + kClasses[cl] + "_" + std::to_string(i + 1);
        ph.subject = subject;
        ph.expression = kClasses[cl];
        ph.synthetic = true;
        Landmarks& lm = ph.lm;
        lm.count = 68;
        for (int k = 0; k < 68; ++k) {
          lm.x_px[k] = lm.y_px[k] = 0.0f;
          lm.confidence[k] = 0.0f;
        }
        for (int k = 0; k < m.num_points; ++k) {
          const int li = m.landmark_index[k];
          if (li < 0 || li >= 68) continue;
          float x = xyz[3 * k], y = xyz[3 * k + 1];
          if (li >= 17 && li <= 26) y += brow_up;
          if (li >= 48) x *= mouth_scale;
          if (li >= 36 && li <= 47) x *= eye_scale;
          // Uniform noise of standard deviation kNoisePx.
          lm.x_px[li] = 128.0f + kPxPerUnit * x + kNoisePx * 3.4641f * (Lcg(&seed) - 0.5f);
          lm.y_px[li] = 128.0f - kPxPerUnit * y + kNoisePx * 3.4641f * (Lcg(&seed) - 0.5f);
          lm.confidence[li] = 1.0f;
        }
        lm.success = true;
        lm.image_width = lm.image_height = 256;
        photos->push_back(ph);
      }
    }
  }
}

}  // namespace myoface::cli::eval_real
