#pragma once
// `myoface eval-real`'s options, declared once: Setup (cmd_eval_real.cpp) binds each to its
// flag and help text; the eval_real_* units read the fields they need.
#include <string>

#include "solver_overrides.h"

namespace myoface::cli::eval_real {

struct Options {
  std::string dir;
  std::string labels;
  std::string rig;
  std::string modes = "single,automatic,calibrated";
  std::string dlib_model = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  float fire = 0.1f;
  myoface::cli::SolverOverrides solver;  // --sparsity, --noise-cap, --expression-prior
  float intensity = -1.0f;
  bool fit_intensity = false;
  bool no_identity = false;
  bool no_temperature = false;
  // The temperature's floors (FitReadingTemperature): the intensity targets.
  float neutral_floor = 0.8f, expression_floor = 0.5f;
  // The neutral floor pooled over the training people's neutral photos, not per person.
  bool pooled_neutral_floor = false;
  bool json = false;
  std::string features;
  std::string reading = "fitted";
  // The fitted reading's model per mode ("" = the mode's default, ReadingChoiceFor).
  std::string reading_model;
  int synthetic = 6;
  std::string write_reading;
};

}  // namespace myoface::cli::eval_real
