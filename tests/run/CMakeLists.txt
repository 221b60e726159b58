# Tests of `myoface run`: options and config, the run loop with injected sources
# (fault injection), and end-to-end runs of the built executable.
if(NOT TARGET myoface_run)
  return()
endif()
myoface_add_test(test_run_config run_config_test.cpp LIBS myoface_run LABELS unit)
myoface_add_test(test_run_loop run_loop_test.cpp
  LIBS myoface_run myoface_rigc myoface_default_rig myoface_test_alloc LABELS integration)
target_include_directories(test_run_loop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
