# myoface_default_rig: the default rig compiled into the library as bytes (default_rig.h).
#
# Build steps: myoface-rigc compiles the rig JSON to a .myo blob (with a depfile, so
# editing the JSON or its OBJ rebuilds it), then embed_blob.cmake writes it as a C++ byte
# array. The source is MYOFACE_DEFAULT_RIG_JSON if set, else models/default/rig.json if it
# exists, else the small test rig models/test/rig.json.
#
# Cross-compiling: myoface-rigc must run on the build machine, so a target build cannot
# use the one it builds. Pass -DMYOFACE_HOST_RIGC=/path/to/host/myoface-rigc (from a
# native build: `cmake --build build --target myoface-rigc`); if it is not given, the
# host tool is built here with ExternalProject from this same source tree (a native
# configure with tools, tests and platform off) and used from there.
set(MYOFACE_DEFAULT_RIG_JSON "" CACHE FILEPATH
    "Rig JSON compiled into the runtime (empty: models/default/rig.json, else models/test/rig.json)")
set(MYOFACE_HOST_RIGC "" CACHE FILEPATH
    "Host-built myoface-rigc to use when cross-compiling (empty: build one with ExternalProject)")

if(MYOFACE_DEFAULT_RIG_JSON)
  set(rig_json "${MYOFACE_DEFAULT_RIG_JSON}")
elseif(EXISTS "${PROJECT_SOURCE_DIR}/models/default/rig.json")
  set(rig_json "${PROJECT_SOURCE_DIR}/models/default/rig.json")
else()
  set(rig_json "${PROJECT_SOURCE_DIR}/models/test/rig.json")
endif()
# The choice above is made at configure time: re-run it when models/default/ appears
# (a new directory entry changes the folder's timestamp).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/models")
if(EXISTS "${PROJECT_SOURCE_DIR}/models/default")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/models/default")
endif()
file(RELATIVE_PATH rig_json_name "${PROJECT_SOURCE_DIR}" "${rig_json}")
message(STATUS "myoface default rig: ${rig_json_name}")

if(MYOFACE_HOST_RIGC)
  set(rigc_command "${MYOFACE_HOST_RIGC}")
  set(rigc_depends "${MYOFACE_HOST_RIGC}")
elseif(CMAKE_CROSSCOMPILING)
  include(ExternalProject)
  set(host_dir "${CMAKE_CURRENT_BINARY_DIR}/host-rigc")
  ExternalProject_Add(myoface_host_rigc
    SOURCE_DIR "${PROJECT_SOURCE_DIR}"
    BINARY_DIR "${host_dir}"
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DMYOFACE_BUILD_TOOLS=OFF -DMYOFACE_BUILD_TESTS=OFF
               -DMYOFACE_BUILD_BENCHMARKS=OFF -DMYOFACE_BUILD_PLATFORM=OFF
               -DMYOFACE_WITH_LIBCAMERA=OFF -DMYOFACE_WITH_DLIB=OFF
    BUILD_COMMAND ${CMAKE_COMMAND} --build "${host_dir}" --target myoface-rigc
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS "${host_dir}/tools/rigc/myoface-rigc")
  set(rigc_command "${host_dir}/tools/rigc/myoface-rigc")
  set(rigc_depends myoface_host_rigc)
else()
  if(NOT TARGET myoface-rigc AND NOT MYOFACE_BUILD_TOOLS)
    # Tools are off but the native host tool is still needed to build the blob.
    add_subdirectory("${PROJECT_SOURCE_DIR}/tools/rigc" "${CMAKE_BINARY_DIR}/tools/rigc")
  endif()
  # With tools on, tools/rigc is added later; the target is resolved at generate time.
  set(rigc_command "$<TARGET_FILE:myoface-rigc>")
  set(rigc_depends myoface-rigc)
endif()

set(blob "${CMAKE_CURRENT_BINARY_DIR}/default_rig.myo")
set(blob_cpp "${CMAKE_CURRENT_BINARY_DIR}/default_rig_blob.cpp")
add_custom_command(
  OUTPUT "${blob}"
  COMMAND ${rigc_command} "${rig_json}" -o "${blob}" --depfile "${blob}.d"
  DEPENDS "${rig_json}" ${rigc_depends}
  DEPFILE "${blob}.d"
  COMMENT "Compiling the default rig ${rig_json_name}"
  VERBATIM)
add_custom_command(
  OUTPUT "${blob_cpp}"
  COMMAND ${CMAKE_COMMAND} -DINPUT=${blob} -DOUTPUT=${blob_cpp} -DSOURCE_NAME=${rig_json_name}
          -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_blob.cmake"
  DEPENDS "${blob}" "${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_blob.cmake"
  COMMENT "Embedding the default rig as bytes"
  VERBATIM)

add_library(myoface_default_rig STATIC "${blob_cpp}")
add_library(myoface::default_rig ALIAS myoface_default_rig)
target_include_directories(myoface_default_rig PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(myoface_default_rig PRIVATE myoface_warnings)
install(TARGETS myoface_default_rig EXPORT myofaceTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
