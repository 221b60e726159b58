# The Debian packages (CPack DEB), one per install component, for the architecture being
# built (amd64 natively, arm64/armhf when cross-compiling):
#   myoface      the program (component `program`); Depends from dpkg-shlibdeps on the
#                stripped binary, so it names exactly the target libraries linked
#   myoface-dev  headers, static libraries, CMake and pkg-config files (component `dev`);
#                Depends on the -dev packages those static libraries need at link time
# Both carry /usr/share/doc/<package>/copyright and changelog.gz (tools/deploy/debian/).
# lintian 2.116 accepts both with no error or warning (tests/packaging/check_lintian.sh).
# Packages install under /usr (CPACK_PACKAGING_INSTALL_PREFIX): configure with
# -DCMAKE_INSTALL_PREFIX=/usr so the library directory is the multiarch one (lib/<triple>).
set(MYOFACE_DEB_MAINTAINER "myoface maintainers <maintainers@users.noreply.myoface.example>"
    CACHE STRING "Maintainer field of the .deb packages (the project's own commit identity by default)")
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(STATUS "myoface packaging: CMAKE_INSTALL_PREFIX is ${CMAKE_INSTALL_PREFIX}; configure "
                 "with -DCMAKE_INSTALL_PREFIX=/usr for .deb packages with multiarch library paths")
endif()

# copyright and changelog.gz for each package's doc directory. The changelog's newest entry
# must name this version (lintian compares them): checked here, so a version bump without
# a changelog entry fails at configure time.
set(deb_doc "${PROJECT_SOURCE_DIR}/tools/deploy/debian")
file(STRINGS "${deb_doc}/changelog" changelog_top LIMIT_COUNT 1)
if(NOT changelog_top MATCHES "^myoface \\(${PROJECT_VERSION}\\) ")
  message(FATAL_ERROR "tools/deploy/debian/changelog: the newest entry is '${changelog_top}', "
                      "expected version ${PROJECT_VERSION}; add an entry for it")
endif()
# Compressed at configure time (gzip -9n: no name or time stamp, reproducible), so that
# installing needs no build step ("all" is not built before install in the cross stage).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${deb_doc}/changelog")
set(changelog_gz "${PROJECT_BINARY_DIR}/deploy/changelog.gz")
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/deploy")
execute_process(COMMAND gzip -9n -c "${deb_doc}/changelog" OUTPUT_FILE "${changelog_gz}"
                RESULT_VARIABLE gzip_rc)
if(NOT gzip_rc EQUAL 0)
  message(FATAL_ERROR "gzip ${deb_doc}/changelog failed: ${gzip_rc}")
endif()
foreach(component program dev)
  if(component STREQUAL program)
    if(NOT MYOFACE_BUILD_TOOLS)
      continue()
    endif()
    set(doc_dir "${CMAKE_INSTALL_DATAROOTDIR}/doc/myoface")
  else()
    set(doc_dir "${CMAKE_INSTALL_DATAROOTDIR}/doc/myoface-dev")
  endif()
  install(FILES "${deb_doc}/copyright" "${changelog_gz}" DESTINATION "${doc_dir}"
          COMPONENT ${component})
endforeach()

set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_GENERATOR "DEB")
set(CPACK_DEB_COMPONENT_INSTALL ON)
if(MYOFACE_BUILD_TOOLS)
  set(CPACK_COMPONENTS_ALL program dev)
else()
  set(CPACK_COMPONENTS_ALL dev)
endif()
set(CPACK_PACKAGE_NAME "myoface")
set(CPACK_PACKAGE_VENDOR "myoface")
set(CPACK_PACKAGE_CONTACT "${MYOFACE_DEB_MAINTAINER}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_STRIP_FILES ON)
# Each package's description below starts with its own summary line. CPack would put
# CPACK_PACKAGE_DESCRIPTION_SUMMARY in front of both unless it is CPack's default, so it is
# set to that default here (it appears in no package).
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_NAME} built using CMake")

set(CPACK_DEBIAN_PROGRAM_PACKAGE_NAME "myoface")
set(CPACK_DEBIAN_PROGRAM_PACKAGE_SECTION "video")
set(CPACK_DEBIAN_PROGRAM_PACKAGE_SHLIBDEPS ON)
# The landmark model is a separate Debian package; recommended, not required (landmark
# files and other trackers work without it).
set(CPACK_DEBIAN_PROGRAM_PACKAGE_RECOMMENDS "libdlib-data")
set(CPACK_DEBIAN_PROGRAM_DESCRIPTION
"camera to facial muscle contractions, head pose and expressions over UDP
myoface tracks a face with dlib's 68 facial landmarks (from a libcamera
camera, images, Y4M video or landmark files), converts the landmarks'
displacements from the person's neutral face into Waters linear-muscle
contractions of a 3D face rig, and streams the contractions, head pose,
expression weights and FACS action units over UDP (its own OSC protocol,
VMC for VSeeFace and VRM avatars, OpenSeeFace packets), or writes them
as CSV or MPEG-4 FAP files. It is built for Raspberry-Pi-class boards
and ships a systemd service with its configuration in
/etc/myoface/myoface.toml.")
if(MYOFACE_BUILD_TOOLS AND CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(CPACK_DEBIAN_PROGRAM_PACKAGE_CONTROL_EXTRA "${PROJECT_SOURCE_DIR}/tools/deploy/conffiles")
endif()

set(CPACK_DEBIAN_DEV_PACKAGE_NAME "myoface-dev")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION "libdevel")
# What the static libraries link (the same list myofaceConfig.cmake finds again). dlib's
# own CMake and pkg-config files name libjpeg, BLAS and LAPACK by path without libdlib-dev
# depending on them, so they are named here too.
set(dev_depends "")
if(TARGET myoface_shape_model)
  list(APPEND dev_depends zlib1g-dev)
endif()
if(TARGET myoface_platform_input)
  list(APPEND dev_depends libstb-dev)
  if(MYOFACE_WITH_LIBCAMERA)
    list(APPEND dev_depends libcamera-dev)
  endif()
  if(MYOFACE_WITH_DLIB)
    list(APPEND dev_depends libdlib-dev libjpeg62-turbo-dev
         "libblas-dev | libblas.so" "liblapack-dev | liblapack.so")
  endif()
endif()
if(dev_depends)
  list(JOIN dev_depends ", " CPACK_DEBIAN_DEV_PACKAGE_DEPENDS)
endif()
set(CPACK_DEBIAN_DEV_DESCRIPTION
"development files for the myoface landmark-to-muscle libraries
Static libraries, C++ headers, a CMake package (find_package(myoface)
with the targets myoface::solver, myoface::solver_host, myoface::runtime,
myoface::rig_host, myoface::default_rig and myoface::platform) and
pkg-config files for building programs on myoface: the contraction solver
(landmarks to Waters muscle contractions, head pose, expression weights),
the host-only solver tools (expression-reading fits, accuracy
evaluation), the face-rig runtime (compiled rigs, deformation, the
compiled-in default rig), the host-only rig compiler (source rigs,
validation, compilation to .myo) and the
platform adapters (image, Y4M and libcamera frame sources, dlib landmark
tracking, UDP, CSV and FAP outputs).")

if(CMAKE_CROSSCOMPILING)
  if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE armhf)
  endif()
  # dpkg-shlibdeps must look at the target's multiarch directory.
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}")
endif()
include(CPack)
