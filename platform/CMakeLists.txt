# Platform adapters. Each optional dependency sits behind one interface, in its own files.
#   input/  frame sources (stb_image, Y4M, libcamera) and landmark detectors (dlib, files)
#   sinks/  OSC/UDP encoders and sender (own OSC 1.0 codec), receiver decoders, CSV/FAP writers
#   http/   the live page of `myoface run --http` (libwebsockets, libjpeg-turbo, three.js)
foreach(part input sinks http)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# myoface::platform: both adapter libraries, for a downstream project that wants all of it.
if(TARGET myoface_platform_input AND TARGET myoface_platform_sinks)
  add_library(myoface_platform INTERFACE)
  add_library(myoface::platform ALIAS myoface_platform)
  target_link_libraries(myoface_platform INTERFACE myoface_platform_input myoface_platform_sinks)
  install(TARGETS myoface_platform EXPORT myofaceTargets)
endif()
