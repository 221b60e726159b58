#pragma once
// Synthetic people: the rig's own faces, for the fitted reading's training only.
//
// A reading fitted on real faces alone learns how these five people differ from the rig
// (every real face, neutral ones included, misfits it the same way) and reads the rig's
// own faces wrongly: its exact neutral as an expression. Synthetic people anchor it: the
// rig's face with a few mm of a person's own shape (brow height, mouth and eye width),
// neutral and each prototype at 35 / 65 / 100 % intensity, frontal at the development
// photos' scale with 0.5 px noise, solved through the same modes. They join every fold's
// training (they hold nothing of a held-out person) and are never counted in a figure.
#include <vector>

#include "eval_real_evaluator.h"
#include "eval_real_photos.h"

namespace myoface::cli::eval_real {

/// Appends `people` synthetic people (21 photos each: neutral and six prototypes at three
/// intensities) to `photos`, marked synthetic; the same draws on every run.
void AddSyntheticPeople(const Evaluator& ev, int people, std::vector<Photo>* photos);

}  // namespace myoface::cli::eval_real
