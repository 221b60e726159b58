# Tests of `myoface run`: options and config, the run loop with injected sources
# (fault injection), and end-to-end runs of the built executable.
if(NOT TARGET myoface_run)
  return()
endif()
myoface_add_test(test_run_config run_config_test.cpp LIBS myoface_run LABELS unit)
myoface_add_test(test_run_loop run_loop_test.cpp
  LIBS myoface_run myoface_rigc myoface_default_rig myoface_test_alloc LABELS integration)
target_include_directories(test_run_loop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The installed pipeline alone (no tools/run code): what an embedding program builds.
myoface_add_test(test_frame_pipeline frame_pipeline_test.cpp
  LIBS myoface_pipeline myoface_rigc myoface_default_rig myoface_test_alloc LABELS unit)
target_include_directories(test_frame_pipeline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET myoface AND TARGET myoface_sinks_test_util)
  find_program(RUN_TEST_OSCDUMP oscdump)
  myoface_add_test(test_run_cli run_cli_test.cpp
    LIBS myoface_rigc myoface_default_rig myoface_runtime myoface_sinks_test_util LABELS integration)
  target_include_directories(test_run_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_run_cli PRIVATE MYOFACE_CLI="${MYOFACE_CLI_UNDER_TEST}"
    MYOFACE_EXAMPLE_CONFIG="${PROJECT_SOURCE_DIR}/tools/deploy/myoface.toml")
  if(RUN_TEST_OSCDUMP)
    target_compile_definitions(test_run_cli PRIVATE MYOFACE_OSCDUMP="${RUN_TEST_OSCDUMP}")
  endif()
  add_dependencies(test_run_cli myoface)
  myoface_add_test(test_run_option_schema run_option_schema_test.cpp
    LIBS myoface_run myoface_sinks_test_util LABELS integration)
  target_compile_definitions(test_run_option_schema PRIVATE MYOFACE_CLI="${MYOFACE_CLI_UNDER_TEST}")
  add_dependencies(test_run_option_schema myoface)
  myoface_add_test(test_cli_robustness cli_robustness_test.cpp
    LIBS myoface_rigc myoface_default_rig myoface_runtime LABELS integration)
  target_include_directories(test_cli_robustness PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_cli_robustness PRIVATE MYOFACE_CLI="${MYOFACE_CLI_UNDER_TEST}")
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    target_compile_definitions(test_cli_robustness PRIVATE MYOFACE_TEST_EMULATED=1)
  endif()
  add_dependencies(test_cli_robustness myoface)
endif()
myoface_add_test(test_run_pipeline pipeline_test.cpp
  LIBS myoface_run myoface_rigc myoface_default_rig myoface_test_alloc LABELS integration)
target_include_directories(test_run_pipeline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
myoface_add_test(test_run_detect_ahead detect_ahead_test.cpp
  LIBS myoface_run myoface_rigc myoface_default_rig myoface_test_alloc LABELS integration)
target_include_directories(test_run_detect_ahead PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/tests/platform)
find_program(RUN_TEST_FFMPEG ffmpeg)
target_compile_definitions(test_run_detect_ahead PRIVATE MYOFACE_FFMPEG="${RUN_TEST_FFMPEG}")
myoface_add_test(test_run_live_detection live_detection_test.cpp
  LIBS myoface_run myoface_rigc myoface_default_rig myoface_test_alloc LABELS integration)
target_include_directories(test_run_live_detection PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Under an emulator (qemu in the cross stages) a background HOG search takes seconds.
if(CMAKE_CROSSCOMPILING_EMULATOR)
  target_compile_definitions(test_run_live_detection PRIVATE MYOFACE_TEST_EMULATED=1)
endif()
