# Soak test (label soak): 1M frames through solver -> deformer -> encoders -> loopback UDP.
# MYOFACE_SOAK_FRAMES overrides the count (the ASan build runs fewer, see docs/robustness.md).
if(TARGET myoface_platform_sinks AND TARGET myoface_default_rig
   AND EXISTS ${PROJECT_SOURCE_DIR}/solver/include/myoface/solver/contraction_solver.h)
  myoface_add_test(test_soak soak_test.cpp
                   LIBS myoface_runtime myoface_default_rig myoface_solver myoface_platform_sinks
                        myoface_test_alloc
                   LABELS soak)
  target_include_directories(test_soak PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
endif()
