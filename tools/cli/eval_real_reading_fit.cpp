#include "eval_real_reading_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>
#include <set>

#include "myoface/solver/expression_reading_fit.h"

namespace myoface::cli::eval_real {

namespace {

/// The candidate fits of `model` (kAny: both models' grids), weakest regularisation first.
std::vector<myoface::ReadingFitOptions> FitGrid(ReadingChoice model) {
  std::vector<myoface::ReadingFitOptions> grid;
  if (model != ReadingChoice::kLogistic) {
    for (float a : {0.1f, 0.2f, 0.35f, 0.5f, 0.7f, 0.9f}) {
      grid.emplace_back();
      grid.back().model = myoface::ReadingModel::kLda;
      grid.back().shrinkage = a;
    }
  }
  if (model != ReadingChoice::kLda) {
    for (float l2 : {0.003f, 0.01f, 0.03f, 0.1f, 0.3f, 1.0f, 3.0f}) {
      grid.emplace_back();
      grid.back().model = myoface::ReadingModel::kLogistic;
      grid.back().l2 = l2;
    }
  }
  return grid;
}

/// What the tables and the generated file print of a fit: "lda 0.5", "logistic 0.01",
/// with a temperature other than 1 "lda 0.5 T 2.31".
std::string FitName(const myoface::ReadingFitOptions& o, float temperature = 1.0f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s %g", myoface::ReadingModelName(o.model),
                static_cast<double>(o.model == myoface::ReadingModel::kLda ? o.shrinkage : o.l2));
  std::string out = buf;
  if (temperature != 1.0f) {
    std::snprintf(buf, sizeof buf, " T %.3g", static_cast<double>(temperature));
    out += buf;
  }
  return out;
}

myoface::ReadingNeutral ReadingNeutralOf(const std::string& mode) {
  return mode == "single"      ? myoface::ReadingNeutral::kModel
         : mode == "automatic" ? myoface::ReadingNeutral::kAutomatic
                               : myoface::ReadingNeutral::kCalibrated;
}

/// Fits on the solved photos `train` (indices into photos/results).
Status FitOn(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
             const std::vector<size_t>& train, const myoface::ReadingFitOptions& fit,
             myoface::ExpressionReadingTable* t) {
  std::vector<float> x;
  std::vector<int> y;
  for (size_t i : train) {
    if (!results[i].solved || results[i].features.size() != myoface::kReadingFeatures) continue;
    x.insert(x.end(), results[i].features.begin(), results[i].features.end());
    y.push_back(ClassIndex(photos[i].expression));
  }
  return myoface::FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), fit, t);
}

/// The class read from `features`, the weight of class `label` and of the class read.
int Read(const myoface::ExpressionReadingTable& t, const std::vector<float>& features, int label,
         float* label_weight, float* top_weight = nullptr) {
  float w[myoface::kReadingClasses];
  myoface::ReadExpression(t, features.data(), w);
  int best = 0;
  for (int c = 1; c < myoface::kReadingClasses; ++c) {
    if (w[c] > w[best]) best = c;
  }
  *label_weight = w[label];
  if (top_weight) *top_weight = w[best];
  return best;
}

/// Leave-one-person-out within `people`: for each person, the reading fitted on the other
/// people of it (and the synthetic people), handed with each of the held person's solved
/// photos to `read(table, photo index)`.
template <typename ReadFn>
Status ForEachLopoRead(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                       const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                       ReadFn&& read) {
  for (const std::string& held : people) {
    std::vector<size_t> train;
    for (size_t i = 0; i < photos.size(); ++i) {
      if (photos[i].synthetic || (photos[i].subject != held && people.count(photos[i].subject))) {
        train.push_back(i);
      }
    }
    myoface::ExpressionReadingTable t;
    MYOFACE_RETURN_IF_ERROR(FitOn(photos, results, train, fit, &t));
    for (size_t i = 0; i < photos.size(); ++i) {
      if (photos[i].subject != held || !results[i].solved) continue;
      read(t, i);
    }
  }
  return Status::Ok();
}

/// Each solved photo of `people` scored by a fit on the others of `people` (and the
/// synthetic people): scores[i * 7 + c] for photo i (other photos' rows left 0), and
/// whether each photo was scored.
Status LopoScores(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                  const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                  std::vector<float>* scores, std::vector<bool>* scored) {
  scores->assign(photos.size() * myoface::kReadingClasses, 0.0f);
  scored->assign(photos.size(), false);
  return ForEachLopoRead(photos, results, people, fit,
                         [&](const myoface::ExpressionReadingTable& t, size_t i) {
                           myoface::ScoreExpression(t, results[i].features.data(),
                                                    scores->data() + i * myoface::kReadingClasses);
                           (*scored)[i] = true;
                         });
}

/// LopoScores of the photos of `people`, packed: `scores` holds kReadingClasses scores per
/// scored photo, `labels` its class and `person` (when set) its person's index in `people`,
/// in photo order (what FitReadingTemperature takes).
Status LopoScoredLabels(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                        const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                        std::vector<float>* scores, std::vector<int>* labels,
                        std::vector<int>* person = nullptr) {
  std::vector<float> all;
  std::vector<bool> scored;
  MYOFACE_RETURN_IF_ERROR(LopoScores(photos, results, people, fit, &all, &scored));
  scores->clear();
  labels->clear();
  if (person) person->clear();
  for (size_t i = 0; i < photos.size(); ++i) {
    if (!scored[i]) continue;
    scores->insert(scores->end(), all.begin() + i * myoface::kReadingClasses,
                   all.begin() + (i + 1) * myoface::kReadingClasses);
    labels->push_back(ClassIndex(photos[i].expression));
    if (person) {
      person->push_back(
          static_cast<int>(std::distance(people.begin(), people.find(photos[i].subject))));
    }
  }
  return Status::Ok();
}

/// The temperature of `fit` (FitReadingTemperature, with the floors) on the photos of
/// `people`, each scored leave-one-person-out within `people`. The neutral floor holds for
/// each of these people (whose neutral photos mostly read neutral), not only pooled over
/// their photos: the three neutral photos of a person read alike, so a pooled median met
/// by two people above it and two below left a new person as likely to read below it.
Status LopoTemperature(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                       const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                       const TemperatureFloors& floors, float* temperature) {
  std::vector<float> s;
  std::vector<int> y, person;
  MYOFACE_RETURN_IF_ERROR(LopoScoredLabels(photos, results, people, fit, &s, &y, &person));
  return myoface::FitReadingTemperature(s.data(), y.data(), static_cast<int>(y.size()), temperature,
                                        floors.neutral, floors.expression,
                                        floors.per_person ? person.data() : nullptr);
}

/// How well `fit` reads the photos of `people`, each read by a fit on the others of it (and
/// the synthetic people): the photos read right, and the mean cross-entropy of their labels
/// at the temperature that minimises it (FitReadingTemperature without floors).
struct LopoMerit {
  int correct = 0;
  double cross_entropy = 0.0;
  /// More right readings; ties: the lower cross-entropy.
  bool BetterThan(const LopoMerit& o) const {
    return correct != o.correct ? correct > o.correct : cross_entropy < o.cross_entropy;
  }
};
Status LopoScore(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                 const std::set<std::string>& people, const myoface::ReadingFitOptions& fit,
                 LopoMerit* merit) {
  std::vector<float> s;
  std::vector<int> y;
  MYOFACE_RETURN_IF_ERROR(LopoScoredLabels(photos, results, people, fit, &s, &y));
  const int n = static_cast<int>(y.size());
  float T = 1.0f;
  MYOFACE_RETURN_IF_ERROR(myoface::FitReadingTemperature(s.data(), y.data(), n, &T));
  *merit = LopoMerit();
  for (int i = 0; i < n; ++i) {
    float w[myoface::kReadingClasses], scaled[myoface::kReadingClasses];
    int best = 0;
    for (int c = 0; c < myoface::kReadingClasses; ++c) {
      scaled[c] = s[static_cast<size_t>(i) * myoface::kReadingClasses + c] / T;
      if (scaled[c] > scaled[best]) best = c;
    }
    myoface::ExpressionWeights(scaled, w);
    merit->correct += best == y[i];
    merit->cross_entropy -= std::log(std::max(w[y[i]], 1e-30f));
  }
  if (n > 0) merit->cross_entropy /= n;
  return Status::Ok();
}

/// The grid's model and regularisation with the most right readings, leave-one-person-out
/// within `people`; ties (common: a few dozen photos) go to the lower held-out
/// cross-entropy, which uses how surely each photo is read, not only whether it is read
/// right.
Status ChooseFit(const std::vector<Photo>& photos, const std::vector<PhotoResult>& results,
                 const std::set<std::string>& people, ReadingChoice model,
                 myoface::ReadingFitOptions* fit) {
  bool first = true;
  LopoMerit best;
  for (const myoface::ReadingFitOptions& candidate : FitGrid(model)) {
    LopoMerit merit;
    MYOFACE_RETURN_IF_ERROR(LopoScore(photos, results, people, candidate, &merit));
    if (first || merit.BetterThan(best)) {
      first = false;
      best = merit;
      *fit = candidate;
    }
  }
  return Status::Ok();
}

void PrintFloats(std::FILE* f, const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    std::fprintf(f, "%s%.6g", i == 0 ? "" : (i % 8 == 0 ? ",\n     " : ", "),
                 static_cast<double>(v[i]));
  }
}

}  // namespace

ReadingChoice ReadingChoiceFor(const std::string& reading_model, const std::string& mode) {
  const std::string name = !reading_model.empty() ? reading_model
                           : mode == "calibrated" ? "any"
                                                  : "lda";
  return name == "lda"        ? ReadingChoice::kLda
         : name == "logistic" ? ReadingChoice::kLogistic
                              : ReadingChoice::kAny;
}

const char* ReadingChoiceName(ReadingChoice c) {
  return c == ReadingChoice::kLda ? "lda" : c == ReadingChoice::kLogistic ? "logistic" : "any";
}

/// Replaces each solved photo's reading by the LOPO reading (nested choice of the
/// regularisation); `chosen[person]` gets the value used for that person, and
/// `held_table` (when set) each held-out person with the table read for them.
Status ReadLeaveOnePersonOut(
    const std::vector<Photo>& photos, ReadingChoice model, const TemperatureFloors* temperature,
    std::vector<PhotoResult>* results, std::map<std::string, std::string>* chosen,
    const std::function<Status(const std::string&, const myoface::ExpressionReadingTable&)>&
        held_table) {
  std::set<std::string> people;
  for (const Photo& p : photos) {
    if (!p.synthetic) people.insert(p.subject);
  }
  if (people.size() < 3) {
    return Status::Error(myoface::StatusCode::kInvalidArgument,
                         "the fitted reading needs photos of at least 3 people for "
                         "leave-one-person-out (use --reading prototypes)");
  }
  for (const std::string& held : people) {
    std::set<std::string> others = people;
    others.erase(held);
    myoface::ReadingFitOptions fit;
    MYOFACE_RETURN_IF_ERROR(ChooseFit(photos, *results, others, model, &fit));
    // The temperature, like the regularisation, from the other people only.
    float T = 1.0f;
    if (temperature) {
      MYOFACE_RETURN_IF_ERROR(LopoTemperature(photos, *results, others, fit, *temperature, &T));
    }
    (*chosen)[held] = FitName(fit, T);
    std::vector<size_t> train;
    for (size_t i = 0; i < photos.size(); ++i) {
      if (photos[i].subject != held) train.push_back(i);
    }
    myoface::ExpressionReadingTable t;
    MYOFACE_RETURN_IF_ERROR(FitOn(photos, *results, train, fit, &t));
    myoface::ScaleExpressionReading(T, &t);
    for (size_t i = 0; i < photos.size(); ++i) {
      PhotoResult& r = (*results)[i];
      if (photos[i].subject != held || !r.solved) continue;
      r.predicted =
          Read(t, r.features, ClassIndex(photos[i].expression), &r.label_weight, &r.top_weight);
    }
    if (held_table) MYOFACE_RETURN_IF_ERROR(held_table(held, t));
  }
  return Status::Ok();
}

/// Writes the compiled-in reading (solver/src/default_expression_reading.cpp): per mode
/// the fit on every person at the regularisation chosen leave-one-person-out over them.
Status WriteReading(const Options& o, const Evaluator& ev, const std::vector<std::string>& modes,
                    const std::vector<Photo>& photos,
                    const std::vector<std::vector<PhotoResult>>& results) {
  auto set = std::make_unique<myoface::ExpressionReadingSet>();
  int class_expression[myoface::kReadingClasses];
  for (int c = 0; c < myoface::kReadingClasses; ++c) {
    class_expression[c] = c == 0 ? -1 : ev.rig().FindExpression(myoface::kReadingClassNames[c]);
  }
  MYOFACE_RETURN_IF_ERROR(
      myoface::MakeExpressionReadingKey(ev.model(), class_expression, &set->key));
  std::set<std::string> people;
  for (const Photo& p : photos) {
    if (!p.synthetic) people.insert(p.subject);
  }
  std::vector<size_t> all(photos.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::string fit_name[myoface::kReadingNeutrals];
  bool have[myoface::kReadingNeutrals] = {};
  for (size_t k = 0; k < modes.size(); ++k) {
    const int n = static_cast<int>(ReadingNeutralOf(modes[k]));
    myoface::ReadingFitOptions fit;
    MYOFACE_RETURN_IF_ERROR(
        ChooseFit(photos, results[k], people, ReadingChoiceFor(o.reading_model, modes[k]), &fit));
    float T = 1.0f;
    if (!o.no_temperature) {
      MYOFACE_RETURN_IF_ERROR(
          LopoTemperature(photos, results[k], people, fit,
                          {o.neutral_floor, o.expression_floor, !o.pooled_neutral_floor}, &T));
    }
    fit_name[n] = FitName(fit, T);
    MYOFACE_RETURN_IF_ERROR(FitOn(photos, results[k], all, fit, &set->table[n]));
    myoface::ScaleExpressionReading(T, &set->table[n]);
    have[n] = true;
  }
  for (int n = 0; n < myoface::kReadingNeutrals; ++n) {
    if (!have[n]) {
      return Status::Error(myoface::StatusCode::kInvalidArgument,
                           "--write-reading needs all three modes (single, automatic, calibrated)");
    }
  }
  std::FILE* f = std::fopen(o.write_reading.c_str(), "w");
  if (!f) {
    return Status::Error(myoface::StatusCode::kIoError, "cannot write %s", o.write_reading.c_str());
  }
  std::fprintf(f,
               "// The default rig's expression reading (expression_reading.h). Written by\n"
               "//   myoface eval-real DIR --write-reading FILE\n"
               "// on %zu photos (%zu real people: the development set of docs/solver.md, \"Real "
               "faces\";\n// the rest synthetic people, eval_real_synthetic_people.cpp):\n"
               "// per kind of neutral, fitted on every person with the model, regularisation and\n"
               "// temperature chosen leave-one-person-out\n"
               "//   rig's neutral: %s\n//   automatic:     %s\n//   calibrated:    %s\n"
               "// Do not edit; re-run the command after changing the rig or the features.\n"
               "#include \"myoface/solver/expression_reading.h\"\n\n"
               "namespace myoface {\nnamespace {\n\n"
               "// clang-format off\n"
               "constexpr ExpressionReadingSet kSet = {\n"
               "  // key: muscles, reading points' neutral x, y, class prototypes\n"
               "  {%d,\n    {",
               photos.size(), people.size(), fit_name[0].c_str(), fit_name[1].c_str(),
               fit_name[2].c_str(), set->key.num_muscles);
  PrintFloats(f, set->key.neutral_xy, myoface::kReadingFeatures);
  std::fprintf(f, "},\n    {");
  for (int c = 0; c < myoface::kReadingClasses; ++c) {
    std::fprintf(f, "%s{", c == 0 ? "" : ",\n     ");
    PrintFloats(f, set->key.prototype[c], set->key.num_muscles);
    std::fprintf(f, "}");
  }
  std::fprintf(f, "}},\n  {\n");
  const char* const kNeutralNames[] = {"the rig's neutral", "automatic neutral",
                                       "calibrated neutral"};
  for (int n = 0; n < myoface::kReadingNeutrals; ++n) {
    std::fprintf(f, "    // %s\n    {{", kNeutralNames[n]);
    for (int c = 0; c < myoface::kReadingClasses; ++c) {
      std::fprintf(f, "%s{", c == 0 ? "" : ",\n      ");
      PrintFloats(f, set->table[n].weight[c], myoface::kReadingFeatures);
      std::fprintf(f, "}");
    }
    std::fprintf(f, "},\n     {");
    PrintFloats(f, set->table[n].bias, myoface::kReadingClasses);
    std::fprintf(f, "}}%s\n", n + 1 < myoface::kReadingNeutrals ? "," : "");
  }
  std::fprintf(f,
               "  }};\n// clang-format on\n\n}  // namespace\n\n"
               "const ExpressionReadingSet& DefaultExpressionReading() { return kSet; }\n\n"
               "}  // namespace myoface\n");
  const bool ok = std::fclose(f) == 0;
  return ok ? Status::Ok()
            : Status::Error(myoface::StatusCode::kIoError, "cannot write %s",
                            o.write_reading.c_str());
}

}  // namespace myoface::cli::eval_real
