# myoface_pipeline: the frame loop (source -> landmarks -> solver -> deformer -> sinks),
# installed as myoface::pipeline for programs that embed myoface (docs/embedding.md).
# Knows only runtime/'s interfaces: no platform code, no CLI, no renderer.
find_package(Threads REQUIRED)
add_library(myoface_pipeline
  src/frame_pipeline.cpp
  src/pipelined_run.cpp
)
add_library(myoface::pipeline ALIAS myoface_pipeline)
target_include_directories(myoface_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(myoface_pipeline PUBLIC myoface_runtime Threads::Threads
                      PRIVATE myoface_warnings)
install(TARGETS myoface_pipeline EXPORT myofaceTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
