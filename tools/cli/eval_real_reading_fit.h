#pragma once
// The fitted expression reading, leave-one-person-out, and the compiled-in tables.
//
// Each photo's reading features (ContractionSolver::ExpressionFeatures: the inner
// landmarks' displacement from the mode's neutral) do not depend on the reading, so the
// reading is re-fitted here per held-out person on the other people's photos of the same
// mode and applied to the held-out person's photos. The regularisation (logistic: the L2
// penalty; LDA: the shrinkage) is chosen inside the training people (nested
// leave-one-person-out), so nothing of the held-out person is used. The compiled-in tables
// (--write-reading) are the same fit on every person.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "eval_real_evaluator.h"
#include "eval_real_options.h"
#include "eval_real_photos.h"
#include "myoface/solver/expression_reading.h"

namespace myoface::cli::eval_real {

/// Which models the nested choice may pick (--reading-model).
enum class ReadingChoice { kAny, kLogistic, kLda };

/// The model choice for `mode`: --reading-model when given, else LDA from the rig's or the
/// automatic neutral and either model (chosen nested, like the regularisation) from the
/// calibrated one. Measured (docs/solver.md, "Real faces"): either model chosen nested
/// reads calibrated photos better than LDA alone (logistic is chosen in every fold), and
/// uncalibrated ones worse (neutral photos read as expressions).
ReadingChoice ReadingChoiceFor(const std::string& reading_model, const std::string& mode);

/// "lda", "logistic" or "any".
const char* ReadingChoiceName(ReadingChoice c);

/// The floors of the temperature fitted on the training people (FitReadingTemperature).
struct TemperatureFloors {
  float neutral = 0.0f, expression = 0.0f;
  /// The neutral floor per training person (of those whose neutral photos mostly read
  /// neutral) instead of over their neutral photos pooled.
  bool per_person = true;
};

/// Replaces each solved photo's reading by the LOPO reading (nested choice of the
/// regularisation); `chosen[person]` gets the value used for that person, and
/// `held_table` (when set) each held-out person with the table read for them.
Status ReadLeaveOnePersonOut(
    const std::vector<Photo>& photos, ReadingChoice model, const TemperatureFloors* temperature,
    std::vector<PhotoResult>* results, std::map<std::string, std::string>* chosen,
    const std::function<Status(const std::string&, const myoface::ExpressionReadingTable&)>&
        held_table);

/// Writes the compiled-in reading (solver/src/default_expression_reading.cpp): per mode
/// the fit on every person at the regularisation chosen leave-one-person-out over them.
/// results[k] are the photos' readings in modes[k].
Status WriteReading(const Options& o, const Evaluator& ev, const std::vector<std::string>& modes,
                    const std::vector<Photo>& photos,
                    const std::vector<std::vector<PhotoResult>>& results);

}  // namespace myoface::cli::eval_real
