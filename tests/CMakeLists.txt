# Test suite: one folder per area, each with its own CMakeLists.txt.
find_package(GTest REQUIRED)
include(GoogleTest)
if(MYOFACE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
# MYOFACE_CLI_UNDER_TEST: how the end-to-end tests start the real `myoface` (their
# MYOFACE_CLI). Natively the executable itself. In a cross build the test binaries run
# under the emulator, and an exec of an ARM program from them fails with ENOEXEC (no
# binfmt_misc on a build machine); so they exec a generated script instead, whose
# #!/bin/sh is the host's shell, which starts the program under the same emulator.
if(TARGET myoface AND CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "' '" emulator_words)
  set(MYOFACE_CLI_UNDER_TEST ${CMAKE_CURRENT_BINARY_DIR}/myoface-under-emulator)
  file(GENERATE OUTPUT ${MYOFACE_CLI_UNDER_TEST}
       CONTENT "#!/bin/sh\nexec '${emulator_words}' '$<TARGET_FILE:myoface>' \"$@\"\n"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                        WORLD_READ WORLD_EXECUTE)
elseif(TARGET myoface)
  set(MYOFACE_CLI_UNDER_TEST "$<TARGET_FILE:myoface>")
endif()
foreach(area common runtime solver platform sinks http tools rig gltf run integration soak bench fuzz packaging)
  # A core-only build (the armhf cross build: no platform layer) has no sinks to test.
  if(area STREQUAL "sinks" AND NOT TARGET myoface_platform_sinks)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
