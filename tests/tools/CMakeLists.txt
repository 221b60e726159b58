# Tests of the host tools: rig JSON loader/writer, Parke–Waters importer and conformance,
# compiled round trip, the embedded default rig and the `myoface` subcommands.
if(NOT TARGET myoface_rigc)
  return()
endif()
find_package(nlohmann_json 3.9 REQUIRED)

myoface_add_test(test_rig_json rig_json_test.cpp
  LIBS myoface_rigc nlohmann_json::nlohmann_json LABELS unit tools)
myoface_add_test(test_waters_import waters_import_test.cpp
  LIBS myoface_rigc LABELS unit tools waters)
myoface_add_test(test_waters_conformance waters_conformance_test.cpp
  LIBS myoface_rigc LABELS tools waters conformance)
myoface_add_test(test_rig_roundtrip rig_roundtrip_test.cpp
  LIBS myoface_rigc myoface_default_rig LABELS unit tools)
# The embedded default rig is compiled by the build machine's rigc; a cross-built test's
# rigc runs on the target, whose libm may round the last bit of a float differently.
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(test_rig_roundtrip PRIVATE MYOFACE_TEST_CROSS_BUILD=1)
endif()
if(TARGET myoface)
  myoface_add_test(test_cli_rig cli_test.cpp LIBS myoface_rigc nlohmann_json::nlohmann_json
                   LABELS tools cli)
  if(CMAKE_CROSSCOMPILING)
    target_compile_definitions(test_cli_rig PRIVATE MYOFACE_TEST_CROSS_BUILD=1)
  endif()
  target_compile_definitions(test_cli_rig PRIVATE MYOFACE_CLI="${MYOFACE_CLI_UNDER_TEST}")
  add_dependencies(test_cli_rig myoface)
  if(TARGET myoface_platform_input)
    # Reads the development data from ../shared beside the source tree (skips without it).
    myoface_add_test(test_cli_eval_real eval_real_test.cpp
      LIBS nlohmann_json::nlohmann_json LABELS tools cli)
    target_compile_definitions(test_cli_eval_real PRIVATE MYOFACE_CLI="${MYOFACE_CLI_UNDER_TEST}")
    if(CMAKE_CROSSCOMPILING_EMULATOR)
      target_compile_definitions(test_cli_eval_real PRIVATE MYOFACE_TEST_EMULATED=1)
    endif()
    if(MYOFACE_SANITIZE)
      target_compile_definitions(test_cli_eval_real PRIVATE MYOFACE_TEST_SANITIZED=1)
    endif()
    add_dependencies(test_cli_eval_real myoface)
  endif()
  # What users get, byte for byte, against the digest kept for main (#14: refactors keep
  # outputs identical). Native builds only: a sanitizer build is slower, and another
  # architecture (aarch64's fused multiply-add) rounds some floats differently.
  if(NOT MYOFACE_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
    find_package(Python3 REQUIRED COMPONENTS Interpreter)
    add_test(NAME outputs_match_golden_digest
      COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/compare-outputs.py
              --check-digest ${PROJECT_SOURCE_DIR}/tests/golden/outputs.sha256
              $<TARGET_FILE:myoface>)
    set_tests_properties(outputs_match_golden_digest PROPERTIES
      SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS "tools;cli;golden")
  endif()
endif()
