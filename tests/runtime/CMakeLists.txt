# Runtime core tests: kernels vs formulas, validation, .myo round trip and corruption,
# deformation (rotation exactness, zero allocation), solver binding Jacobian, the arena and
# measured arena sizes, header-lean.
add_library(myoface_test_rigs STATIC test_rigs.cpp)
# The test rigs are compiled from source forms (CompileRig): host code.
target_link_libraries(myoface_test_rigs PUBLIC myoface_rig_host GTest::gtest PRIVATE myoface_warnings)

myoface_add_test(test_runtime_kernels muscle_kernels_test.cpp LIBS myoface_test_rigs LABELS unit)
myoface_add_test(test_runtime_validate rig_validate_test.cpp LIBS myoface_test_rigs LABELS unit)
myoface_add_test(test_runtime_format rig_format_test.cpp LIBS myoface_test_rigs myoface_test_alloc LABELS unit)
myoface_add_test(test_runtime_deformer deformer_test.cpp LIBS myoface_test_rigs myoface_test_alloc LABELS unit)
myoface_add_test(test_runtime_binding rig_solver_binding_test.cpp LIBS myoface_test_rigs myoface_test_alloc LABELS unit)
myoface_add_test(test_runtime_arena arena_test.cpp LIBS myoface_runtime LABELS unit)
# Measured arena sizes are exact, for the test rigs and (when built) the default rig.
myoface_add_test(test_runtime_arena_bytes arena_bytes_test.cpp LIBS myoface_test_rigs LABELS unit)
if(TARGET myoface_default_rig)
  target_link_libraries(test_runtime_arena_bytes PRIVATE myoface_default_rig)
  target_compile_definitions(test_runtime_arena_bytes PRIVATE MYOFACE_TEST_DEFAULT_RIG=1)
endif()

# The board path holds no host code. myoface_rig_host (the rig's source form, validation,
# compiler, whole-file I/O) is for the host: nm proves myoface_runtime's archive defines
# and calls none of its symbols (tests/solver does the same for myoface_solver_host), and
# the link closure of every board library is walked here so that linking either host
# library from runtime, solver, core or pipeline fails at configure time.
add_test(NAME runtime_board_has_no_host_code
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_board_symbols.sh ${CMAKE_NM}
                 $<TARGET_FILE:myoface_runtime> $<TARGET_FILE:myoface_rig_host>
                 CompileRig ValidateRigSource MuscleParamsFrom OpenInputFile ReadWholeFile
                 WriteWholeFile SameFile)
set_tests_properties(runtime_board_has_no_host_code PROPERTIES LABELS "unit")
function(myoface_check_board_links board)
  set(todo ${board})
  set(seen "")
  while(todo)
    list(POP_FRONT todo t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(aliased ${t} ALIASED_TARGET)
    if(aliased)
      list(APPEND todo ${aliased})
      continue()
    endif()
    if(t STREQUAL "myoface_rig_host" OR t STREQUAL "myoface_solver_host")
      message(FATAL_ERROR "${board} links ${t}: host code on the board path "
                          "(runtime/CMakeLists.txt and solver/CMakeLists.txt say who may link it)")
    endif()
    get_target_property(type ${t} TYPE)
    set(links "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${t} LINK_LIBRARIES)
      if(direct)
        list(APPEND links ${direct})
      endif()
    endif()
    get_target_property(iface ${t} INTERFACE_LINK_LIBRARIES)
    if(iface)
      list(APPEND links ${iface})
    endif()
    foreach(l IN LISTS links)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
      list(APPEND todo ${l})
    endforeach()
  endwhile()
endfunction()
foreach(board myoface_core myoface_solver myoface_runtime myoface_pipeline)
  myoface_check_board_links(${board})
endforeach()

# Header-lean: one generated TU per public runtime header (so each must be self-contained),
# compiled by a target that sees only runtime/, solver/ and core/include: it links no
# myoface library, so no usage requirement can add Eigen's or anyone else's directory.
file(GLOB_RECURSE MYOFACE_RUNTIME_HEADERS CONFIGURE_DEPENDS
     RELATIVE ${PROJECT_SOURCE_DIR}/runtime/include ${PROJECT_SOURCE_DIR}/runtime/include/*.h)
# The board part: every runtime header but the host-only ones (the rig's source form, its
# validation and compiler, whole-file reads) must also do without <string> and <vector>
# (libstdc++'s guard macros), so nothing the board compiles pulls them in.
set(MYOFACE_HOST_ONLY_HEADERS myoface/runtime/rig_source.h myoface/runtime/rig_validate.h
    myoface/runtime/rig_compiler.h myoface/runtime/whole_file.h)
set(_lean_sources)
foreach(h IN LISTS MYOFACE_RUNTIME_HEADERS)
  string(MAKE_C_IDENTIFIER "${h}" _id)
  set(_tu ${CMAKE_CURRENT_BINARY_DIR}/header_lean/${_id}.cpp)
  set(_board_check "")
  if(NOT h IN_LIST MYOFACE_HOST_ONLY_HEADERS)
    set(_board_check "#if defined(_GLIBCXX_STRING) || defined(_GLIBCXX_VECTOR)
#error \"${h} is a board header but included <string> or <vector>\"
#endif
")
  endif()
  file(CONFIGURE OUTPUT ${_tu} CONTENT "// Generated: ${h} alone, standard library only.
#include \"${h}\"
#if defined(EIGEN_WORLD_VERSION)
#error \"${h} included Eigen\"
#endif
${_board_check}")
  list(APPEND _lean_sources ${_tu})
endforeach()
# The solver's and the frame pipeline's public headers are held to the board rule too
# (the solver's two host-only headers, expression_reading_fit.h and solver_accuracy.h,
# need neither <string> nor <vector> either).
file(GLOB_RECURSE MYOFACE_SOLVER_HEADERS CONFIGURE_DEPENDS
     RELATIVE ${PROJECT_SOURCE_DIR}/solver/include ${PROJECT_SOURCE_DIR}/solver/include/*.h)
file(GLOB_RECURSE MYOFACE_PIPELINE_HEADERS CONFIGURE_DEPENDS
     RELATIVE ${PROJECT_SOURCE_DIR}/pipeline/include ${PROJECT_SOURCE_DIR}/pipeline/include/*.h)
foreach(h IN LISTS MYOFACE_SOLVER_HEADERS MYOFACE_PIPELINE_HEADERS)
  string(MAKE_C_IDENTIFIER "${h}" _id)
  set(_tu ${CMAKE_CURRENT_BINARY_DIR}/header_lean/${_id}.cpp)
  file(CONFIGURE OUTPUT ${_tu} CONTENT "// Generated: ${h} alone, standard library only.
#include \"${h}\"
#if defined(EIGEN_WORLD_VERSION)
#error \"${h} included Eigen\"
#endif
#if defined(_GLIBCXX_STRING) || defined(_GLIBCXX_VECTOR)
#error \"${h} is a board header but included <string> or <vector>\"
#endif
")
  list(APPEND _lean_sources ${_tu})
endforeach()
add_executable(test_header_lean header_lean_test.cpp ${_lean_sources})
target_include_directories(test_header_lean PRIVATE ${PROJECT_SOURCE_DIR}/runtime/include
                           ${PROJECT_SOURCE_DIR}/solver/include ${PROJECT_SOURCE_DIR}/core/include
                           ${PROJECT_SOURCE_DIR}/pipeline/include)
target_link_libraries(test_header_lean PRIVATE GTest::gtest GTest::gtest_main myoface_warnings)
gtest_discover_tests(test_header_lean DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "unit")

if(MYOFACE_BUILD_BENCHMARKS)
  add_executable(bench_deform bench_deform.cpp)
  target_link_libraries(bench_deform PRIVATE myoface_test_rigs benchmark::benchmark myoface_warnings)
  target_compile_definitions(bench_deform PRIVATE MYOFACE_WATERS_DIR="${MYOFACE_WATERS_DIR}")
  # The Waters rows need the Parke–Waters importer (tools/rigc); without it they report "absent".
  if(TARGET myoface_rigc)
    target_link_libraries(bench_deform PRIVATE myoface_rigc)
    target_compile_definitions(bench_deform PRIVATE MYOFACE_BENCH_WATERS=1)
  endif()
  # The Default rows need the compiled-in default rig (runtime/default_rig).
  if(TARGET myoface_default_rig)
    target_link_libraries(bench_deform PRIVATE myoface_default_rig)
    target_compile_definitions(bench_deform PRIVATE MYOFACE_BENCH_DEFAULT_RIG=1)
  endif()
endif()
