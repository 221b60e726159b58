# CMake package (find_package(myoface)) and pkg-config file for downstream users.
# The targets installed here are registered with EXPORT myofaceTargets by each folder.
install(EXPORT myofaceTargets NAMESPACE myoface:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/myoface)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/myofaceConfig.cmake.in
  ${PROJECT_BINARY_DIR}/myofaceConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/myoface)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/myofaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/myofaceConfig.cmake ${PROJECT_BINARY_DIR}/myofaceConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/myoface)
configure_file(${PROJECT_SOURCE_DIR}/cmake/myoface.pc.in ${PROJECT_BINARY_DIR}/myoface.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/myoface.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Deployment files: example config, systemd unit (for the .deb and `cmake --install`).
if(MYOFACE_BUILD_TOOLS)
  install(FILES ${PROJECT_SOURCE_DIR}/tools/deploy/myoface.toml
          DESTINATION ${CMAKE_INSTALL_DATADIR}/myoface/examples)
  # /etc/myoface/myoface.toml is the service's config: installed as a conffile by the
  # .deb (dpkg keeps local edits on upgrade). With a non-/usr prefix it goes under the prefix.
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    install(FILES ${PROJECT_SOURCE_DIR}/tools/deploy/myoface.toml DESTINATION /etc/myoface)
    install(FILES ${PROJECT_SOURCE_DIR}/tools/deploy/myoface.service
            DESTINATION /lib/systemd/system)
  else()
    install(FILES ${PROJECT_SOURCE_DIR}/tools/deploy/myoface.toml
            DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/myoface)
    install(FILES ${PROJECT_SOURCE_DIR}/tools/deploy/myoface.service
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/systemd/system)
  endif()
  install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()

# CPack: a .deb for the architecture being built (amd64 natively, arm64/armhf when
# cross-compiling). Depends: comes from dpkg-shlibdeps on the built binaries, so it names
# exactly the target libraries linked (libcamera, dlib, toml++, ...).
# The .deb installs under /usr (CPACK_PACKAGING_INSTALL_PREFIX). Configure with
# -DCMAKE_INSTALL_PREFIX=/usr so that the library directory is the multiarch one
# (lib/<triple>) and the /etc conffile and systemd unit are included.
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(STATUS "myoface packaging: CMAKE_INSTALL_PREFIX is ${CMAKE_INSTALL_PREFIX}; configure "
                 "with -DCMAKE_INSTALL_PREFIX=/usr for a .deb with /etc/myoface and the systemd unit")
endif()
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "myoface")
set(CPACK_PACKAGE_VENDOR "myoface")
set(CPACK_PACKAGE_CONTACT "myoface maintainers <myoface@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_DEBIAN_PACKAGE_SECTION "video")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
if(CMAKE_CROSSCOMPILING)
  if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE armhf)
  endif()
  # dpkg-shlibdeps must look at the target's multiarch directory.
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}")
endif()
# The landmark model is a separate Debian package; recommended, not required (landmark
# files and other trackers work without it).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libdlib-data")
if(MYOFACE_BUILD_TOOLS AND CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${PROJECT_SOURCE_DIR}/tools/deploy/conffiles")
endif()
include(CPack)
