# Runtime core tests: kernels vs formulas, validation, .myo round trip and corruption,
# deformation (rotation exactness, zero allocation), solver binding Jacobian, header-lean.
add_library(myoface_test_rigs STATIC test_rigs.cpp)
target_link_libraries(myoface_test_rigs PUBLIC myoface_runtime GTest::gtest PRIVATE myoface_warnings)

myoface_add_test(test_runtime_kernels muscle_kernels_test.cpp LIBS myoface_test_rigs LABELS unit)
myoface_add_test(test_runtime_validate rig_validate_test.cpp LIBS myoface_test_rigs LABELS unit)
myoface_add_test(test_runtime_format rig_format_test.cpp LIBS myoface_test_rigs myoface_test_alloc LABELS unit)
myoface_add_test(test_runtime_deformer deformer_test.cpp LIBS myoface_test_rigs myoface_test_alloc LABELS unit)
