# Fuzz targets, one per parser that reads outside data (docs/fuzzing.md).
#   MYOFACE_FUZZ=ON (clang): fuzz_<name> are libFuzzer binaries; tools/fuzz.sh runs them.
#   otherwise:               fuzz_replay_<name> run the same target code once over every
#                            file of corpus/<name>/ as a CTest test (label fuzz-replay), so
#                            the seeds and regression inputs are checked in every build.
add_library(myoface_fuzz_support STATIC fuzz_input_file.cpp)
target_link_libraries(myoface_fuzz_support PRIVATE myoface_warnings)

set(MYOFACE_FUZZ_CORPUS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_property(GLOBAL PROPERTY MYOFACE_FUZZERS "")

# myoface_add_fuzzer(<name> SOURCES src... LIBS libs...)
function(myoface_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  if(MYOFACE_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} ${F_SOURCES})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_replay_${name})
    add_executable(${target} ${F_SOURCES} fuzz_replay_main.cpp)
    add_test(NAME ${target} COMMAND ${target} ${MYOFACE_FUZZ_CORPUS_DIR}/${name})
    set_tests_properties(${target} PROPERTIES LABELS "fuzz-replay" TIMEOUT 120)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${F_LIBS} myoface_fuzz_support myoface_warnings)
  set_property(GLOBAL APPEND PROPERTY MYOFACE_FUZZERS ${target})
endfunction()

myoface_add_fuzzer(myo_loader SOURCES fuzz_myo_loader.cpp LIBS myoface_runtime)

if(TARGET myoface_platform_input)
  myoface_add_fuzzer(pts_reader SOURCES fuzz_pts_reader.cpp LIBS myoface_platform_input)
  myoface_add_fuzzer(landmark_csv SOURCES fuzz_landmark_csv.cpp LIBS myoface_platform_input)
  myoface_add_fuzzer(y4m SOURCES fuzz_y4m.cpp LIBS myoface_platform_input)
  find_package(ZLIB REQUIRED)
  myoface_add_fuzzer(myl_loader SOURCES fuzz_myl_loader.cpp LIBS myoface_shape_model ZLIB::ZLIB)
  # stb_image compiled from the system header into the target (instrumented decoder).
  pkg_check_modules(FUZZ_STB REQUIRED stb)
  myoface_add_fuzzer(image_source SOURCES fuzz_image_source.cpp stb_image_instrumented.cpp
                     LIBS myoface_platform_input)
  # Three kinds of UB in Debian's stb_image 2.27 that are not memory errors: a corrupt
  # JPEG scan consumes more bits than it read (code_bits < 0; later versions return 0s),
  # and stbi__grow_buffer_unsafe then shifts the 32-bit code buffer by 32 (the shift
  # wraps, the corrupt image decodes to garbage or fails); a JPEG's DC coefficient times
  # its dequantisation factor (a 16-bit table, or a DC summed over many blocks) overflows
  # an int in stbi__jpeg_decode_block (it wraps to a garbage pixel; 2.28 checks it); a PNG
  # whose first IDAT is empty makes stbi__getn memcpy 0 bytes to a null buffer. Only those
  # three checks are off, for this file only; ASan and every other UBSan check stay on
  # (docs/fuzzing.md). GCC 12 ignores -fno-sanitize=shift-exponent on its own, so the
  # asan (GCC) build turns off the shift group for this file.
  set_source_files_properties(stb_image_instrumented.cpp PROPERTIES COMPILE_OPTIONS
      "$<IF:$<CXX_COMPILER_ID:Clang>,-fno-sanitize=shift-exponent,-fno-sanitize=shift>;-fno-sanitize=nonnull-attribute;-fno-sanitize=signed-integer-overflow")
  set(_image_target fuzz_replay_image_source)
  if(MYOFACE_FUZZ)
    set(_image_target fuzz_image_source)
  endif()
  target_include_directories(${_image_target} SYSTEM PRIVATE ${FUZZ_STB_INCLUDE_DIRS})
endif()

if(TARGET myoface_platform_sinks)
  myoface_add_fuzzer(myoface_decoder SOURCES fuzz_myoface_decoder.cpp LIBS myoface_platform_sinks)
  myoface_add_fuzzer(vmc_decoder SOURCES fuzz_vmc_decoder.cpp LIBS myoface_platform_sinks)
  myoface_add_fuzzer(openseeface_decoder SOURCES fuzz_openseeface_decoder.cpp
                     LIBS myoface_platform_sinks)
endif()

if(TARGET myoface_rigc)
  myoface_add_fuzzer(rig_json SOURCES fuzz_rig_json.cpp LIBS myoface_rigc)
  myoface_add_fuzzer(waters_import SOURCES fuzz_waters_import.cpp LIBS myoface_rigc)
endif()

if(TARGET myoface_run)
  myoface_add_fuzzer(run_config SOURCES fuzz_run_config.cpp LIBS myoface_run)
endif()

# Regression tests for the bugs the fuzzers found, in ordinary builds (label fuzz-replay).
if(NOT MYOFACE_FUZZ AND TARGET myoface_platform_sinks)
  myoface_add_test(fuzz_decoder_regression_test decoder_regression_test.cpp
                   LIBS myoface_platform_sinks LABELS fuzz-replay)
endif()

if(NOT MYOFACE_FUZZ AND TARGET myoface_rigc)
  myoface_add_test(fuzz_rig_json_regression_test rig_json_regression_test.cpp
                   LIBS myoface_rigc LABELS fuzz-replay)
  target_compile_definitions(fuzz_rig_json_regression_test
                             PRIVATE MYOFACE_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
endif()

# One target that builds every fuzzer (or replayer) of this configuration.
get_property(_fuzzers GLOBAL PROPERTY MYOFACE_FUZZERS)
add_custom_target(fuzzers DEPENDS ${_fuzzers})

# The program that wrote the decoder seeds from the project's own encoders (run by hand,
# see docs/fuzzing.md); not part of the fuzz build.
if(NOT MYOFACE_FUZZ AND TARGET myoface_platform_sinks
   AND EXISTS ${PROJECT_SOURCE_DIR}/tests/sinks/sink_test_util.cpp)
  add_executable(fuzz_make_decoder_seeds make_decoder_seeds.cpp
                 ${PROJECT_SOURCE_DIR}/tests/sinks/sink_test_util.cpp)
  target_include_directories(fuzz_make_decoder_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/sinks)
  target_link_libraries(fuzz_make_decoder_seeds PRIVATE myoface_platform_sinks myoface_warnings)
endif()
