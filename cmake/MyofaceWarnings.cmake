# Warnings for the project's own targets only (third-party headers are included as SYSTEM).
add_library(myoface_warnings INTERFACE)
target_compile_options(myoface_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(MYOFACE_WERROR)
  target_compile_options(myoface_warnings INTERFACE -Werror)
endif()
if(MYOFACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MYOFACE_TSAN)
  if(MYOFACE_SANITIZE)
    message(FATAL_ERROR "MYOFACE_TSAN and MYOFACE_SANITIZE (ASan) cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
install(TARGETS myoface_warnings EXPORT myofaceTargets)

# myoface_add_test(NAME src... [LIBS libs...] [LABELS labels...])
# One GoogleTest binary registered with CTest (tests discovered at build time, so a
# cross build runs them through CMAKE_CROSSCOMPILING_EMULATOR).
function(myoface_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main myoface_warnings)
  target_compile_definitions(${name} PRIVATE
    MYOFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MYOFACE_WATERS_DIR="${MYOFACE_WATERS_DIR}"
    MYOFACE_DLIB_MODEL="${MYOFACE_DLIB_MODEL}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST TEST_LIST ${name}_TESTS DISCOVERY_TIMEOUT 120)
  # The labels are set by a file of our own that ctest reads after the discovered tests:
  # gtest_discover_tests flattens its PROPERTIES list, so LABELS "unit;sinks" became
  # LABELS unit + a bogus property "sinks" (only the first label applied), and no escaping
  # of the ';' survives its argument parsing (CMake 3.25). ${name}_TESTS is the list of
  # test names its generated file defines.
  if(T_LABELS)
    set(_labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    file(WRITE ${_labels_file}
         "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_labels_file})
  endif()
endfunction()
