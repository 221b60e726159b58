# Shared test helpers: the allocation counter every zero-allocation test links.
add_library(myoface_test_alloc STATIC alloc_counter.cpp)
target_include_directories(myoface_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

myoface_add_test(test_status status_test.cpp LIBS myoface_core LABELS unit)
myoface_add_test(test_alloc_counter alloc_counter_test.cpp LIBS myoface_test_alloc LABELS unit)
# The one rotation and the angle constants against the copies they replaced.
myoface_add_test(test_rotation rotation_test.cpp LIBS myoface_core LABELS unit)
myoface_add_test(test_ibug68 ibug68_test.cpp LIBS myoface_core LABELS unit)
myoface_add_test(test_span span_test.cpp LIBS myoface_core LABELS unit)

# The base tier is std-only and light: one generated TU per core header, compiled with
# core/include alone on the include path (no myoface library linked, so no usage
# requirement adds a directory). Each fails to compile if its header pulls in Eigen or
# the heavy containers (<string>, <vector>, <map>, <memory>: libstdc++'s guard macros).
file(GLOB_RECURSE MYOFACE_CORE_HEADERS CONFIGURE_DEPENDS
     RELATIVE ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/core/include/*.h)
set(_core_lean_sources)
foreach(h IN LISTS MYOFACE_CORE_HEADERS)
  string(MAKE_C_IDENTIFIER "${h}" _id)
  set(_tu ${CMAKE_CURRENT_BINARY_DIR}/core_lean/${_id}.cpp)
  file(CONFIGURE OUTPUT ${_tu} CONTENT "// Generated: ${h} alone, standard include path only.
#include \"${h}\"
#if defined(EIGEN_WORLD_VERSION)
#error \"${h} included Eigen\"
#endif
#if defined(_GLIBCXX_STRING) || defined(_GLIBCXX_VECTOR) || defined(_GLIBCXX_MAP) || defined(_GLIBCXX_MEMORY)
#error \"${h} included <string>, <vector>, <map> or <memory>\"
#endif
")
  list(APPEND _core_lean_sources ${_tu})
endforeach()
add_executable(test_core_header_lean core_header_lean_test.cpp ${_core_lean_sources})
target_include_directories(test_core_header_lean PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(test_core_header_lean PRIVATE GTest::gtest GTest::gtest_main myoface_warnings)
gtest_discover_tests(test_core_header_lean DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "unit")
