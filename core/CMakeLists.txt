# myoface_core: the base tier every other library builds on (the vocabulary types and
# fixed capacities). The standard library only: no Eigen, no OS headers.
add_library(myoface_core
  src/status.cpp
  src/face_state.cpp
)
add_library(myoface::core ALIAS myoface_core)
target_include_directories(myoface_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(myoface_core PRIVATE myoface_warnings)
install(TARGETS myoface_core EXPORT myofaceTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
