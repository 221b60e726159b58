cmake_minimum_required(VERSION 3.25)
project(myoface VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Camera-to-face-parameters runtime: landmarks to Waters muscle contractions")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# 64-bit file offsets and inode numbers on 32-bit targets (armhf). Without it glibc's
# readdir()/stat() fail with EOVERFLOW on filesystems with 64-bit inodes (overlayfs, btrfs,
# NFS) and fopen() refuses files over 2 GiB (long Y4M recordings). Harmless on 64-bit.
add_compile_definitions(_FILE_OFFSET_BITS=64)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(MYOFACE_BUILD_TESTS "Build the test suite" ON)
option(MYOFACE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(MYOFACE_BUILD_TOOLS "Build the myoface command line (needs CLI11, nlohmann-json, ...)" ON)
option(MYOFACE_BUILD_PLATFORM "Build the platform layer (stb_image, Y4M, UDP/OSC)" ON)
option(MYOFACE_WITH_LIBCAMERA "Build the libcamera frame source" ON)
option(MYOFACE_WITH_DLIB "Build the dlib landmark detector" ON)
option(MYOFACE_WITH_HTTP "Build the live page (libwebsockets, libjpeg, npm at build time)" ON)
option(MYOFACE_WERROR "Treat warnings as errors (CI)" OFF)
option(MYOFACE_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(MYOFACE_TSAN "Build with ThreadSanitizer" OFF)
option(MYOFACE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; instruments the whole build)" OFF)
set(MYOFACE_WATERS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/reference/waters-face"
    CACHE PATH "Parke-Waters reference data for conformance tests")
set(MYOFACE_DLIB_MODEL "/usr/share/dlib/shape_predictor_68_face_landmarks.dat"
    CACHE FILEPATH "dlib 68-point shape predictor model")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(MyofaceWarnings)
include(MyofaceFuzz)

# install() calls without a COMPONENT ship in the -dev package (cmake/MyofacePackaging.cmake).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME dev)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig)

add_subdirectory(core)
add_subdirectory(solver)
add_subdirectory(runtime)
add_subdirectory(pipeline)
if(MYOFACE_BUILD_PLATFORM)
  add_subdirectory(platform)
endif()
if(MYOFACE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(MYOFACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(MyofacePackaging)
