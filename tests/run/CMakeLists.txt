# Tests of `myoface run`: options and config, the run loop with injected sources
# (fault injection), and end-to-end runs of the built executable.
if(TARGET myoface_run)
  myoface_add_test(test_run_config run_config_test.cpp LIBS myoface_run LABELS unit)
endif()
