#pragma once
// The labelled set eval-real reads: DIR/labels.csv (`file,subject,expression`), each file a
// landmark CSV in the project's format (its first row with a face) or an image run through
// dlib; and the seven classes in the order every table uses.
#include <string>
#include <vector>

#include "eval_real_options.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"

namespace myoface::cli::eval_real {

struct Photo {
  std::string file, subject, expression;
  Landmarks lm;
  bool synthetic = false;  // one of the rig's own faces (training only, never reported)
};

// The classes in the order the tables use; a prediction outside them is "other".
inline constexpr const char* kClasses[] = {"neutral", "happiness", "sadness", "surprise",
                                           "anger",   "disgust",   "fear"};
constexpr int kNumClasses = 7;

/// The index of `name` in kClasses, -1 when it is none of them.
int ClassIndex(const std::string& name);

/// Reads o.labels (default o.dir/labels.csv) and each photo it lists, in its order.
Status ReadPhotos(const Options& o, std::vector<Photo>* photos);

}  // namespace myoface::cli::eval_real
