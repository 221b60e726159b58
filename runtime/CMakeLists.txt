# myoface_runtime: rig model, compiled format, influence tables, deformation, interfaces.
# Public headers include only the standard library (and solver/ headers, which are std-only).
add_library(myoface_runtime
  src/arena.cpp
  src/crc32.cpp
  src/deformer.cpp
  src/muscle_kernels.cpp
  src/muscle_kind.cpp
  src/pupil_locator.cpp
  src/rig.cpp
  src/rig_loader.cpp
  src/rig_solver_binding.cpp
  src/stream_frame.cpp
)
add_library(myoface::runtime ALIAS myoface_runtime)
target_include_directories(myoface_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(myoface_runtime PUBLIC myoface_solver PRIVATE myoface_warnings)
# Installed as myoface::runtime, the same name the in-tree alias gives, so downstream code
# reads the same after find_package(myoface).
set_target_properties(myoface_runtime PROPERTIES EXPORT_NAME runtime)
install(TARGETS myoface_runtime EXPORT myofaceTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# myoface_rig_host: the host side of the rig, never linked by the board path (runtime,
# solver, pipeline): the source form (rig_source.h), its validation (rig_validate.h), the
# compiler to .myo (rig_compiler.h) and whole-file reads and writes (whole_file.h). These
# need <string>, <vector> and the heap; the board only loads what they produce. Headers
# stay in include/myoface/runtime/ (installed above); tests/runtime checks that
# myoface_runtime's archive defines none of this library's symbols.
add_library(myoface_rig_host
  src/rig_compiler.cpp
  src/rig_source.cpp
  src/rig_validate.cpp
  src/whole_file.cpp
)
add_library(myoface::rig_host ALIAS myoface_rig_host)
target_link_libraries(myoface_rig_host PUBLIC myoface_runtime PRIVATE myoface_warnings)
install(TARGETS myoface_rig_host EXPORT myofaceTargets)

# The compiled-in default rig (bytes generated at build time; see default_rig/CMakeLists.txt).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/default_rig/CMakeLists.txt)
  add_subdirectory(default_rig)
endif()
