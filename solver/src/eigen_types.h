#pragma once
// Eigen types with a compile-time maximum size (private to solver/src). A matrix of these
// types keeps its storage inline, so resizing within the maximum and every decomposition
// on it runs without touching the heap (see tests/solver/solver_no_malloc_test.cpp).
#include <Eigen/Core>

#include "identity_basis.h"
#include "myoface/core/limits.h"

namespace myoface::solver_detail {

/// Rows of the contraction system: two image coordinates per feature point.
constexpr int kMaxRows = 2 * kMaxLandmarks;

/// Pose increments solved jointly with the contractions (rotation 3, scale 1, shift 2).
constexpr int kPoseUnknowns = 6;
/// Unknowns of the bounded least-squares step: contractions, the pose increment and the
/// identity modes (solved on cold frames).
constexpr int kMaxUnknowns = kMaxMuscles + kPoseUnknowns + kMaxIdentityModes;

/// Square matrix over the unknowns (normal equations, Hessians).
using MatM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxUnknowns,
                           kMaxUnknowns>;
/// Vector over the unknowns.
using VecM = Eigen::Matrix<float, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxUnknowns, 1>;
/// The design matrix A of the contraction step (2L x unknowns).
using MatA =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxRows, kMaxUnknowns>;
/// Vector over rows of A.
using VecR = Eigen::Matrix<float, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRows, 1>;

}  // namespace myoface::solver_detail
