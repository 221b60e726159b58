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
  src/solver_accuracy.cpp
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
