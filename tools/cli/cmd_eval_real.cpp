// `myoface eval-real DIR`: how the solver reads real faces. DIR holds labelled photos or
// landmark files and a labels.csv (`file,subject,expression`; a file is a landmark CSV in
// the project's format, its first row used, or an image run through dlib). Each photo is
// solved on its own (no smoothing) in three neutral modes, each leave-one-photo-out:
//   single      the rig's neutral (what a stranger's single photo gives);
//   automatic   the neutral the solver estimates from the same person's other photos,
//               unlabelled (the least expressive of them, as on video);
//   calibrated  the person's own labelled neutral photos (CalibrateNeutral), the photo
//               itself left out.
// The expression weights are the fitted reading (expression_reading.h) re-fitted
// leave-one-person-out on the photos' reading features (each person read by a fit on the
// others plus synthetic people; --reading prototypes: the rig's prototype fit instead);
// --write-reading writes the same fit on every person as the compiled-in tables.
// Printed per mode: top-1 accuracy, neutral accuracy, the labelled expression's weight,
// the confusion matrix, and per expression the firing rate (normalised contraction >= a
// threshold) and mean of each muscle of its prototype. `--json` prints the same as JSON.
// This file holds the options' flags and the steps of a run; the rest lives beside it:
// eval_real_photos (the labelled set), eval_real_evaluator (solving in each mode),
// eval_real_synthetic_people, eval_real_reading_fit (the LOPO fit, --write-reading) and
// eval_real_report (the tables, text and JSON).
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "eval_real_evaluator.h"
#include "eval_real_options.h"
#include "eval_real_photos.h"
#include "eval_real_reading_fit.h"
#include "eval_real_report.h"
#include "eval_real_synthetic_people.h"
#include "myoface/solver/expression_reading.h"
#include "rig_loading.h"

namespace {

using namespace myoface::cli;
using namespace myoface::cli::eval_real;
using myoface::Status;

/// Prints `st` as the command's error and returns the exit code of a runtime failure.
int Fail(const Status& st) {
  std::fprintf(stderr, "myoface eval-real: %s\n", st.message());
  return kExitError;
}

/// --modes as a list; false (the message printed) when it names something else.
bool ParseModes(const std::string& list, std::vector<std::string>* modes) {
  std::stringstream ss(list);
  std::string m;
  while (std::getline(ss, m, ',')) {
    if (m != "single" && m != "automatic" && m != "calibrated") {
      std::fprintf(stderr,
                   "myoface eval-real: --modes takes single, automatic, calibrated; got \"%s\"\n",
                   m.c_str());
      return false;
    }
    modes->push_back(m);
  }
  return true;
}

/// --fit-intensity: every mode solved at each intensity of a grid, and each person's
/// photos taken from the intensity fitted on the other people (leave-one-person-out);
/// the fitted values go to `out` and, as text, to stdout.
Status SolveAtFittedIntensity(const Options& o, Evaluator* ev,
                              const std::vector<std::string>& modes,
                              const std::vector<Photo>& photos,
                              const std::set<std::string>& subjects, Json* out,
                              std::vector<std::vector<PhotoResult>>* chosen) {
  std::vector<float> grid;
  for (int g = 2; g <= 10; ++g) grid.push_back(0.1f * g);
  // results[g][mode][photo]
  std::vector<std::vector<std::vector<PhotoResult>>> results(grid.size());
  for (size_t g = 0; g < grid.size(); ++g) {
    results[g].resize(modes.size());
    MYOFACE_RETURN_IF_ERROR(ev->SetIntensity(grid[g]));
    for (size_t k = 0; k < modes.size(); ++k) {
      MYOFACE_RETURN_IF_ERROR(ev->Run(modes[k], photos, &results[g][k]));
    }
  }
  // The intensity with the most right readings over every mode on `train` photos
  // (ties: the larger, closer to the rig's prototypes).
  auto best = [&](const std::string& held_out) {
    size_t bg = 0;
    int bc = -1;
    for (size_t g = 0; g < grid.size(); ++g) {
      int correct = 0;
      for (size_t k = 0; k < modes.size(); ++k) {
        for (size_t i = 0; i < photos.size(); ++i) {
          if (photos[i].subject == held_out || photos[i].synthetic) continue;
          correct += results[g][k][i].predicted == ClassIndex(photos[i].expression);
        }
      }
      if (correct >= bc) {
        bc = correct;
        bg = g;
      }
    }
    return bg;
  };
  Json fitted = Json::object();
  for (size_t k = 0; k < modes.size(); ++k) (*chosen)[k].assign(photos.size(), PhotoResult());
  for (const std::string& subject : subjects) {
    const size_t g = best(subject);
    fitted[subject] = grid[g];
    for (size_t k = 0; k < modes.size(); ++k) {
      for (size_t i = 0; i < photos.size(); ++i) {
        if (photos[i].subject == subject) (*chosen)[k][i] = results[g][k][i];
      }
    }
  }
  const float all = grid[best("")];
  (*out)["intensity_fitted_without"] = fitted;
  (*out)["intensity_fitted_on_all"] = all;
  if (!o.json) {
    std::printf("expression intensity fitted leave-one-person-out (grid 0.2..1.0):");
    for (auto& [subject, value] : fitted.items()) {
      std::printf(" without %s %.1f", subject.c_str(), value.get<double>());
    }
    std::printf("; on all people %.1f\n\n", static_cast<double>(all));
  }
  return Status::Ok();
}

/// Per mode, the photos' readings: at the configured intensity, or with --fit-intensity
/// at the intensity fitted on the other people (leave-one-person-out).
Status SolveModes(const Options& o, Evaluator* ev, const std::vector<std::string>& modes,
                  const std::vector<Photo>& photos, const std::set<std::string>& subjects,
                  Json* out, std::vector<std::vector<PhotoResult>>* chosen) {
  if (o.fit_intensity) return SolveAtFittedIntensity(o, ev, modes, photos, subjects, out, chosen);
  for (size_t k = 0; k < modes.size(); ++k) {
    MYOFACE_RETURN_IF_ERROR(ev->Run(modes[k], photos, &(*chosen)[k]));
  }
  return Status::Ok();
}

/// --reading fitted: each mode's readings replaced by the reading fitted leave-one-person-
/// out (and, with the informed prior, each held-out person solved again with it); the fits
/// used go to `out` and, as text, to stdout.
Status ReadFitted(const Options& o, Evaluator* ev, const std::vector<std::string>& modes,
                  const std::vector<Photo>& photos, Json* out,
                  std::vector<std::vector<PhotoResult>>* chosen) {
  Json fits = Json::object();
  Json models = Json::object();
  for (size_t k = 0; k < modes.size(); ++k) {
    const ReadingChoice reading_model = ReadingChoiceFor(o.reading_model, modes[k]);
    models[modes[k]] = ReadingChoiceName(reading_model);
    std::map<std::string, std::string> used;
    const TemperatureFloors floors{o.neutral_floor, o.expression_floor, !o.pooled_neutral_floor};
    auto resolve = [&](const std::string& held, const myoface::ExpressionReadingTable& t) {
      return ev->Resolve(modes[k], photos, held, t, &(*chosen)[k]);
    };
    MYOFACE_RETURN_IF_ERROR(ReadLeaveOnePersonOut(
        photos, reading_model, o.no_temperature ? nullptr : &floors, &(*chosen)[k], &used,
        ev->informed_on()
            ? std::function<Status(const std::string&, const myoface::ExpressionReadingTable&)>(
                  resolve)
            : nullptr));
    Json m = Json::object();
    for (const auto& [person, a] : used) m[person] = a;
    fits[modes[k]] = m;
    if (!o.json) {
      std::printf(
          "%s: reading fitted leave-one-person-out (%s), model and temperature chosen on the "
          "others:",
          modes[k].c_str(), ReadingChoiceName(reading_model));
      for (const auto& [person, fit] : used) {
        std::printf(" without %s %s", person.c_str(), fit.c_str());
      }
      std::printf("\n");
    }
  }
  (*out)["reading"] = "fitted, leave-one-person-out";
  (*out)["reading_model"] = models;
  (*out)["reading_fit_without"] = fits;
  if (!o.json) std::printf("\n");
  return Status::Ok();
}

/// --features: each solved photo's reading features per mode, a CSV row each; false (the
/// message printed) when the file cannot be opened.
bool WriteFeatures(const std::string& path, const std::vector<std::string>& modes,
                   const std::vector<Photo>& photos,
                   const std::vector<std::vector<PhotoResult>>& chosen) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "myoface eval-real: cannot write %s\n", path.c_str());
    return false;
  }
  std::fprintf(f, "mode,file,subject,expression,features...\n");
  for (size_t k = 0; k < modes.size(); ++k) {
    for (size_t i = 0; i < photos.size(); ++i) {
      const PhotoResult& p = chosen[k][i];
      if (!p.solved) continue;
      std::fprintf(f, "%s,%s,%s,%s", modes[k].c_str(), photos[i].file.c_str(),
                   photos[i].subject.c_str(), photos[i].expression.c_str());
      for (float v : p.features) std::fprintf(f, ",%.5f", static_cast<double>(v));
      std::fprintf(f, "\n");
    }
  }
  std::fclose(f);
  return true;
}

int Execute(const Options& o) {
  std::vector<std::string> modes;
  if (!ParseModes(o.modes, &modes)) return kExitUsage;
  if (o.fit_intensity && o.reading != "prototypes") {
    std::fprintf(stderr,
                 "myoface eval-real: --fit-intensity fits the prototype fit's intensity; add "
                 "--reading prototypes\n");
    return kExitUsage;
  }
  std::vector<Photo> photos;
  Status st = ReadPhotos(o, &photos);
  if (!st.ok()) return Fail(st);
  Evaluator ev;
  if (!(st = ev.Init(o)).ok()) return Fail(st);
  std::set<std::string> subjects;
  for (const Photo& p : photos) subjects.insert(p.subject);
  const size_t real_photos = photos.size();
  if (o.reading == "fitted") AddSyntheticPeople(ev, o.synthetic, &photos);
  Json out;
  out["photos"] = real_photos;
  out["synthetic_photos"] = photos.size() - real_photos;
  out["subjects"] = subjects.size();
  out["fire_threshold"] = o.fire;
  out["modes"] = Json::array();
  if (!o.json) {
    std::printf(
        "%zu photos of %zu people, rig \"%s\"; each photo solved on its own, its neutral "
        "from the same person's other photos (leave-one-photo-out)\n\n",
        real_photos, subjects.size(), ev.rig().name());
  }
  std::vector<std::vector<PhotoResult>> chosen(modes.size());
  if (!(st = SolveModes(o, &ev, modes, photos, subjects, &out, &chosen)).ok()) return Fail(st);
  if (!o.write_reading.empty()) {
    if (!(st = WriteReading(o, ev, modes, photos, chosen)).ok()) return Fail(st);
  }
  if (o.reading == "fitted") {
    if (!(st = ReadFitted(o, &ev, modes, photos, &out, &chosen)).ok()) return Fail(st);
  } else {
    out["reading"] = "prototypes";
  }
  if (!o.features.empty() && !WriteFeatures(o.features, modes, photos, chosen)) {
    return kExitError;
  }
  for (size_t k = 0; k < modes.size(); ++k) {
    const ModeResult r = Aggregate(modes[k], photos, chosen[k]);
    if (o.json) {
      out["modes"].push_back(ModeJson(ev, r));
    } else {
      PrintMode(ev, r);
    }
  }
  if (o.json) std::printf("%s\n", out.dump(2).c_str());
  return kExitOk;
}

void Setup(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "eval-real", "Accuracy on labelled photos of real faces (landmark CSVs or images)");
  cmd->add_option("dir", o->dir, "Directory with the photos / landmark files and labels.csv")
      ->required();
  cmd->add_option("--labels", o->labels,
                  "Labels file (file,subject,expression); default DIR/labels.csv");
  myoface::cli::AddRigOption(cmd, &o->rig);
  cmd->add_option("--modes", o->modes, "Comma-separated: single, automatic, calibrated")
      ->capture_default_str();
  cmd->add_option("--fire", o->fire, "A muscle fires at this fraction of its range")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--dlib-model", o->dlib_model, "dlib 68-point shape predictor (for images)")
      ->capture_default_str();
  o->solver.AddOptions(cmd);
  cmd->add_option("--intensity", o->intensity,
                  "Override the expression intensity (SolverConfig::expression_intensity)")
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_flag("--fit-intensity", o->fit_intensity,
                "Fit the expression intensity leave-one-person-out and report each person at "
                "the value fitted on the others");
  cmd->add_flag("--no-identity", o->no_identity,
                "Solve without the identity modes (SolverConfig::identity = false)");
  cmd->add_flag("--no-temperature", o->no_temperature,
                "Fitted reading: keep the fit's own weights (temperature 1) instead of the "
                "temperature fitted leave-one-person-out on the training people");
  cmd->add_option("--neutral-floor", o->neutral_floor,
                  "Temperature: the median neutral weight of each training person's neutral "
                  "photos (of those whose neutral photos mostly read neutral) stays at least "
                  "this")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--pooled-neutral-floor", o->pooled_neutral_floor,
                "Temperature: the neutral floor on the median over all the training people's "
                "neutral photos pooled instead of per person (before 2026-12-22)");
  cmd->add_option("--expression-floor", o->expression_floor,
                  "Temperature: the median weight of the training people's expressive photos "
                  "read right stays at least this")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Print JSON instead of tables");
  cmd->add_option("--reading", o->reading,
                  "Expression weights: fitted (the reading re-fitted leave-one-person-out "
                  "on these photos) or prototypes (the rig's prototype fit)")
      ->check(CLI::IsMember({"fitted", "prototypes"}))
      ->capture_default_str();
  cmd->add_option("--synthetic", o->synthetic,
                  "Synthetic people (the rig's own faces) added to the fitted reading's "
                  "training")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--reading-model", o->reading_model,
                  "The fitted reading's model in every mode: logistic (regression), lda "
                  "(shrinkage) or any (the better of them, chosen leave-one-person-out like the "
                  "regularisation); default lda from the rig's and the automatic neutral, any "
                  "from the calibrated one")
      ->check(CLI::IsMember({"any", "logistic", "lda"}));
  cmd->add_option("--write-reading", o->write_reading,
                  "Write the reading fitted on every photo as the compiled-in tables "
                  "(solver/src/default_expression_reading.cpp)");
  cmd->add_option("--features", o->features,
                  "Write each photo's signed normalised contractions per mode to this CSV");
  cmd->callback([o, exit_code] { *exit_code = Execute(*o); });
}

}  // namespace

MYOFACE_COMMAND("eval-real", Setup);
