# myoface_solver: pure numerics (Eigen kept private to the .cpp files).
add_library(myoface_solver
  src/box_qp.cpp
  src/weak_perspective_pose.cpp
  src/auto_neutral.cpp
  src/expression_fit.cpp
  src/expression_reading.cpp
  src/default_expression_reading.cpp
  src/identity_basis.cpp
  src/one_euro_filter.cpp
  src/person_calibration.cpp
  src/eye_estimator.cpp
  src/contraction_solver.cpp
  src/solver_init.cpp
  src/solver_normal_equations.cpp
  src/solver_temporal.cpp
  src/solver_calibration.cpp
)
add_library(myoface::solver ALIAS myoface_solver)
target_include_directories(myoface_solver PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Eigen only inside the build: it is header-only, so the installed static library needs
# nothing of it and find_package(myoface) does not look for it.
target_link_libraries(myoface_solver PUBLIC myoface_core
  PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen> myoface_warnings)
install(TARGETS myoface_solver EXPORT myofaceTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# myoface_solver_host: the host side of the solver, never linked by the board path (core,
# solver, runtime, pipeline): fitting an expression reading (expression_reading_fit.h) and
# the synthetic accuracy evaluation (solver_accuracy.h). They allocate, and the fits are
# most of the reading's code; the board only reads the fitted tables. Linked by
# `myoface eval-real` / `eval-solver` (the CLI) and tests. Headers stay in
# include/myoface/solver/ (installed above); tests/solver checks that myoface_solver's
# archive defines none of this library's symbols.
add_library(myoface_solver_host
  src/expression_reading_fit.cpp
  src/solver_accuracy.cpp
)
add_library(myoface::solver_host ALIAS myoface_solver_host)
target_link_libraries(myoface_solver_host PUBLIC myoface_solver
  PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen> myoface_warnings)
install(TARGETS myoface_solver_host EXPORT myofaceTargets)
