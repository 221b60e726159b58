# myoface_run: the main loop of `myoface run` (and its options/config), as a library so
# tests can drive it with injected sources (fault injection) and check its outputs.
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
add_library(myoface_run STATIC
  run_config.cpp
  run_signals.cpp
  toml_key_depth.cpp
  run_loop.cpp
  detect_ahead_stage.cpp
  file_sinks.cpp
  run_option_schema.cpp
  run_option_needs.cpp
  preview_writer.cpp
)
target_include_directories(myoface_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(myoface_run
  PUBLIC myoface_pipeline myoface_runtime Threads::Threads myoface_platform_input myoface_platform_sinks
         myoface_platform_http myoface_render
  PRIVATE myoface_rig_host tomlplusplus::tomlplusplus myoface_warnings)  # rig_host: whole_file
