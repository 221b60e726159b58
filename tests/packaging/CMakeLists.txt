# Packaging and footprint checks (label `packaging`).
#
# myoface-footprint-probe: init heap/arena bytes and per-frame allocations of the runtime
# path for the default rig (tools/footprint.sh prints its numbers; as a test it fails if a
# frame allocates). In a cross build it runs under the QEMU emulator like every test.
if(TARGET myoface_default_rig)
  add_executable(myoface-footprint-probe footprint_probe.cpp)
  target_link_libraries(myoface-footprint-probe PRIVATE
    myoface_runtime myoface_default_rig myoface_test_alloc myoface_warnings)
  add_test(NAME footprint_probe COMMAND myoface-footprint-probe)
  set_tests_properties(footprint_probe PROPERTIES LABELS "packaging;footprint")
endif()

# emulator_thread_fork: a thread and a fork must work on the target ABI. Under QEMU this
# checks the emulator's loader prefix (toolchains/common-linux-cross.cmake): a dynamic
# loader from another glibc build than the libc.so.6 it loads makes pthread_create and
# fork spin forever, so the test then fails by its timeout instead of some suite hanging.
find_package(Threads REQUIRED)
add_executable(myoface-thread-fork-probe thread_fork_probe.cpp)
target_link_libraries(myoface-thread-fork-probe PRIVATE Threads::Threads myoface_warnings)
add_test(NAME emulator_thread_fork COMMAND myoface-thread-fork-probe)
set_tests_properties(emulator_thread_fork PROPERTIES LABELS packaging TIMEOUT 60)

# deb_package: builds this build's .deb packages (myoface, myoface-dev) with CPack (into a
# scratch directory) and inspects them with dpkg-deb and lintian — architecture, Depends
# against every NEEDED library and pkg-config Requires, installed files, no lintian error
# or warning (check_deb.sh).
# Host tools only (no emulator). Needs the whole build, as `cpack` installs every target.
# On by default in cross builds (where the package is the deliverable); natively opt in
# with -DMYOFACE_TEST_DEB=ON (cpack re-installs the whole build).
if(CMAKE_CROSSCOMPILING)
  option(MYOFACE_TEST_DEB "Register the deb_package test (cpack + dpkg-deb checks)" ON)
else()
  option(MYOFACE_TEST_DEB "Register the deb_package test (cpack + dpkg-deb checks)" OFF)
endif()
# The Debian architecture this build targets (the test's expectation, worked out here
# rather than taken from MyofacePackaging.cmake, which is included after tests/).
find_program(MYOFACE_DPKG_DEB dpkg-deb)
find_program(MYOFACE_DPKG dpkg)
set(deb_arch "")
if(CMAKE_CROSSCOMPILING)
  if(CMAKE_LIBRARY_ARCHITECTURE STREQUAL "aarch64-linux-gnu")
    set(deb_arch arm64)
  elseif(CMAKE_LIBRARY_ARCHITECTURE STREQUAL "arm-linux-gnueabihf")
    set(deb_arch armhf)
  endif()
elseif(MYOFACE_DPKG)
  execute_process(COMMAND ${MYOFACE_DPKG} --print-architecture
                  OUTPUT_VARIABLE deb_arch OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
if(MYOFACE_TEST_DEB AND MYOFACE_DPKG_DEB AND deb_arch AND CMAKE_LIBRARY_ARCHITECTURE)
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(system_prefix 1)
  else()
    set(system_prefix 0)
  endif()
  if(TARGET myoface)
    set(with_tools 1)
  else()
    set(with_tools 0)
  endif()
  add_test(NAME deb_package
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.sh ${CMAKE_BINARY_DIR}
            ${deb_arch} ${CMAKE_LIBRARY_ARCHITECTURE}
            ${CMAKE_INSTALL_LIBDIR} ${with_tools} ${system_prefix})
  # CPack installs into its own staging directory; keep it and install_tree (both install
  # this build) from running at once. Other tests run beside them: a RUN_SERIAL here left
  # a core idle for the whole of cpack and lintian.
  set_tests_properties(deb_package PROPERTIES LABELS packaging TIMEOUT 900
                       RESOURCE_LOCK myoface_install)
endif()

# install_tree: `cmake --install` stays inside its prefix (and uses /etc and
# /lib/systemd/system for /usr only), and two downstream projects, one with
# find_package(myoface), one a Makefile with pkg-config, build against the moved install
# tree and run (check_install.sh). Native builds with the CLI only: the consumers run here.
if(NOT CMAKE_CROSSCOMPILING AND TARGET myoface AND TARGET myoface_platform)
  add_test(NAME install_tree
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_BINARY_DIR}
            ${PROJECT_SOURCE_DIR} ${CMAKE_INSTALL_LIBDIR})
  set_tests_properties(install_tree PROPERTIES LABELS packaging TIMEOUT 600
                       RESOURCE_LOCK myoface_install)
  # A sanitized build installs instrumented static libraries: the consumers must compile
  # and link with the same sanitizers, or they cannot resolve the runtime's symbols.
  if(MYOFACE_SANITIZE)
    set_property(TEST install_tree APPEND PROPERTY ENVIRONMENT
      "MYOFACE_CONSUMER_FLAGS=-fsanitize=address,undefined")
  elseif(MYOFACE_TSAN)
    set_property(TEST install_tree APPEND PROPERTY ENVIRONMENT
      "MYOFACE_CONSUMER_FLAGS=-fsanitize=thread")
  endif()
endif()
