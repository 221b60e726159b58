# Platform adapters. Each optional dependency sits behind one interface, in its own files.
#   input/  frame sources (stb_image, Y4M, libcamera) and landmark detectors (dlib, files)
#   sinks/  OSC/UDP encoders and sender (own OSC 1.0 codec), receiver decoders, CSV/FAP writers
foreach(part input sinks)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
