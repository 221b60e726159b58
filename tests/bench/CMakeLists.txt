# End-to-end benchmark driver for tools/bench.sh (the run loop on a clip).
if(NOT TARGET myoface_run OR NOT MYOFACE_BUILD_BENCHMARKS)
  return()
endif()
add_executable(bench_run_clip run_clip.cpp)
target_link_libraries(bench_run_clip PRIVATE myoface_run myoface_rigc myoface_default_rig myoface_warnings)
find_package(dlib QUIET)
if(dlib_FOUND)
  add_executable(bench_naive_dlib naive_dlib.cpp)
  target_link_libraries(bench_naive_dlib PRIVATE myoface_platform_input dlib::dlib myoface_warnings)
  # dlib is templates instantiated here: optimise them like the detector's own file.
  target_compile_options(bench_naive_dlib PRIVATE -O3)
endif()
# Live-source latency, today's detections vs the detector's background thread (issue 17).
add_executable(bench_live_latency live_latency.cpp)
target_include_directories(bench_live_latency PRIVATE ${PROJECT_SOURCE_DIR}/tests/run)
target_link_libraries(bench_live_latency PRIVATE myoface_run myoface_rigc myoface_default_rig
  myoface_warnings)
