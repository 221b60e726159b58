# Shared test helpers: the allocation counter every zero-allocation test links.
add_library(myoface_test_alloc STATIC alloc_counter.cpp)
target_include_directories(myoface_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

myoface_add_test(test_status status_test.cpp LIBS myoface_solver LABELS unit)
myoface_add_test(test_alloc_counter alloc_counter_test.cpp LIBS myoface_test_alloc LABELS unit)
