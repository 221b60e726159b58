myoface_add_test(test_status status_test.cpp LIBS myoface_solver LABELS unit)
