# Solver tests: unit tests of the numerics, the synthetic-model accuracy checks, the
# zero-allocation proof and the benchmark. SyntheticFace is the test-side model.
add_library(myoface_test_synthetic_face STATIC synthetic_face.cpp)
target_include_directories(myoface_test_synthetic_face PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(myoface_test_synthetic_face PUBLIC myoface_solver PRIVATE myoface_warnings)

# Internal headers (solver/src) are visible to the unit tests of the internal pieces.
set(MYOFACE_SOLVER_SRC_DIR ${PROJECT_SOURCE_DIR}/solver/src)

myoface_add_test(test_solver_box_qp box_qp_test.cpp LIBS myoface_solver Eigen3::Eigen LABELS unit)
target_include_directories(test_solver_box_qp PRIVATE ${MYOFACE_SOLVER_SRC_DIR})
myoface_add_test(test_solver_pose weak_perspective_pose_test.cpp LIBS myoface_solver Eigen3::Eigen LABELS unit)
target_include_directories(test_solver_pose PRIVATE ${MYOFACE_SOLVER_SRC_DIR})
myoface_add_test(test_one_euro_filter one_euro_filter_test.cpp LIBS myoface_solver LABELS unit)
myoface_add_test(test_expression_reading expression_reading_test.cpp LIBS myoface_solver_host LABELS unit)
myoface_add_test(test_person_calibration person_calibration_test.cpp LIBS myoface_solver LABELS unit)
myoface_add_test(test_contraction_solver contraction_solver_test.cpp solver_test_frames.cpp
                 LIBS myoface_test_synthetic_face Eigen3::Eigen LABELS unit)
myoface_add_test(test_solver_bad_input solver_bad_input_test.cpp solver_test_frames.cpp
                 LIBS myoface_test_synthetic_face Eigen3::Eigen LABELS unit)
myoface_add_test(test_solver_accuracy solver_accuracy_test.cpp
                 LIBS myoface_test_synthetic_face myoface_solver_host LABELS unit)

# The board library holds no host code: nm proves myoface_solver's archive defines and
# calls none of myoface_solver_host's symbols (the fits, the accuracy evaluation); the
# script is the runtime's (tests/runtime), which also walks the board libraries' links.
add_test(NAME solver_board_has_no_host_code
         COMMAND ${PROJECT_SOURCE_DIR}/tests/runtime/check_board_symbols.sh ${CMAKE_NM}
                 $<TARGET_FILE:myoface_solver> $<TARGET_FILE:myoface_solver_host>
                 FitExpressionReading FitReadingTemperature ScaleExpressionReading
                 MakeExpressionReadingKey ReadingModelName EvaluateSolverAccuracy)
set_tests_properties(solver_board_has_no_host_code PROPERTIES LABELS "unit")

# Zero-allocation proof: the solver sources compiled again with EIGEN_RUNTIME_NO_MALLOC and
# assertions on, so Eigen aborts on any heap use while set_is_malloc_allowed(false).
get_target_property(MYOFACE_SOLVER_SOURCES myoface_solver SOURCES)
list(TRANSFORM MYOFACE_SOLVER_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/solver/)
add_library(myoface_solver_nomalloc STATIC ${MYOFACE_SOLVER_SOURCES})
target_include_directories(myoface_solver_nomalloc PUBLIC ${PROJECT_SOURCE_DIR}/solver/include)
target_compile_definitions(myoface_solver_nomalloc PUBLIC EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(myoface_solver_nomalloc PUBLIC -UNDEBUG)
target_link_libraries(myoface_solver_nomalloc PUBLIC myoface_core Eigen3::Eigen PRIVATE myoface_warnings)
add_library(myoface_test_synthetic_face_nomalloc STATIC synthetic_face.cpp)
target_include_directories(myoface_test_synthetic_face_nomalloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(myoface_test_synthetic_face_nomalloc PUBLIC myoface_solver_nomalloc PRIVATE myoface_warnings)
myoface_add_test(test_solver_no_malloc solver_no_malloc_test.cpp solver_test_frames.cpp
                 LIBS myoface_test_synthetic_face_nomalloc myoface_test_alloc LABELS unit)

if(MYOFACE_BUILD_BENCHMARKS)
  add_executable(bench_solver bench_solver.cpp solver_test_frames.cpp)
  target_include_directories(bench_solver PRIVATE ${MYOFACE_SOLVER_SRC_DIR})
  target_link_libraries(bench_solver PRIVATE myoface_test_synthetic_face myoface_test_alloc
                        Eigen3::Eigen benchmark::benchmark myoface_warnings)
  if(TARGET myoface_runtime AND TARGET myoface_default_rig)
    target_link_libraries(bench_solver PRIVATE myoface_runtime myoface_default_rig)
    target_compile_definitions(bench_solver PRIVATE MYOFACE_BENCH_DEFAULT_RIG)
  endif()
endif()

# The same accuracy checks on the project's default rig through the core's binding.
if(TARGET myoface_runtime AND TARGET myoface_default_rig)
  myoface_add_test(test_solver_default_rig solver_default_rig_test.cpp
                   LIBS myoface_runtime myoface_default_rig myoface_solver_host myoface_test_alloc
                   LABELS unit)
endif()
