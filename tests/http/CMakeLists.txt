# The live page (platform/http): the server over real loopback sockets, and the whole page
# in Debian's headless Chromium against a real `myoface run --http`.
if(NOT MYOFACE_WITH_HTTP OR NOT TARGET myoface_platform_http)
  return()
endif()
myoface_add_test(test_live_page_server live_page_server_test.cpp
  LIBS myoface_platform_http myoface_test_alloc LABELS integration)
if(TARGET myoface AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME live_page_browser
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_live_page_test.sh $<TARGET_FILE:myoface>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(live_page_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       LABELS "integration" RUN_SERIAL TRUE)
endif()
if(MYOFACE_BUILD_BENCHMARKS)
  add_executable(bench_live_page bench_live_page.cpp)
  target_link_libraries(bench_live_page PRIVATE myoface_platform_http benchmark::benchmark
                        Threads::Threads myoface_warnings)
endif()
