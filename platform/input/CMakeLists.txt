# myoface_platform_input: frame sources (stb_image stills, Y4M video, libcamera) and
# landmark detectors (dlib with tracking, landmark files). libcamera and dlib are private
# dependencies: no public header includes them, each sits behind a factory function.
# The compact landmark model (.myl) loader and predictor: standard library only (+ zlib's
# CRC-32), no dlib, so a board build can run the compact model; the arena is runtime's.
find_package(ZLIB REQUIRED)
add_library(myoface_shape_model
  src/shape_model_loader.cpp
  src/shape_predictor.cpp
)
target_include_directories(myoface_shape_model PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/platform/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(myoface_shape_model PUBLIC myoface_runtime PRIVATE ZLIB::ZLIB myoface_warnings)
# The per-frame cascade: optimised whatever the build type (it is the tracked frame's cost).
set_source_files_properties(src/shape_predictor.cpp PROPERTIES COMPILE_OPTIONS "-O3")
install(TARGETS myoface_shape_model EXPORT myofaceTargets)

add_library(myoface_platform_input
  src/image_source.cpp
  src/image_format.cpp
  src/jpeg_huffman_check.cpp
  src/png_chunk_check.cpp
  src/pnm_header_check.cpp
  src/y4m_header.cpp
  src/y4m_source.cpp
  src/fd_reader.cpp
  src/landmark_pts.cpp
  src/landmark_csv.cpp
  src/camera_frame.cpp
  src/frame_recycler.cpp
  src/frame_source_factory.cpp
  src/frame_digest.cpp
  src/landmark_model_path.cpp
)
add_library(myoface::platform_input ALIAS myoface_platform_input)
target_include_directories(myoface_platform_input PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/platform/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Only runtime's interface headers (FrameSource, LandmarkDetector, GrayView) are used, no
# runtime code: take its include path, not the library, so this adapter library builds
# (and its tests run) independently of the runtime's own sources.
target_include_directories(myoface_platform_input PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/runtime/include>)
# One host piece is linked: whole_file (non-blocking, fstat-checked opens of inputs), from
# myoface_rig_host (runtime/CMakeLists.txt).
target_link_libraries(myoface_platform_input PUBLIC myoface_solver myoface_shape_model
                      PRIVATE myoface_rig_host myoface_warnings ZLIB::ZLIB)

# stb_image: Debian's libstb-dev ships a compiled libstb exporting the stbi_* symbols,
# so we link it instead of compiling STB_IMAGE_IMPLEMENTATION ourselves.
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_link_libraries(myoface_platform_input PRIVATE PkgConfig::STB)

if(MYOFACE_WITH_LIBCAMERA)
  pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
  target_sources(myoface_platform_input PRIVATE src/camera_source_libcamera.cpp)
  target_link_libraries(myoface_platform_input PRIVATE PkgConfig::LIBCAMERA)
  target_compile_definitions(myoface_platform_input PUBLIC MYOFACE_HAVE_LIBCAMERA=1)
else()
  target_sources(myoface_platform_input PRIVATE src/camera_source_absent.cpp)
endif()

if(MYOFACE_WITH_DLIB)
  find_package(dlib REQUIRED)
  target_sources(myoface_platform_input PRIVATE src/dlib_landmark_detector.cpp src/dlib_face_detector.cpp
                 src/shape_model_compiler.cpp src/face_search_worker.cpp)
  find_package(Threads REQUIRED)  # the live detector's face-search thread
  target_link_libraries(myoface_platform_input PRIVATE dlib::dlib Threads::Threads)
  target_compile_definitions(myoface_platform_input PUBLIC MYOFACE_HAVE_DLIB=1)
  # dlib is mostly templates instantiated in our own translation unit: without
  # optimisation the HOG detector and shape predictor are 10-50x slower, so this one
  # file is always optimised, whatever the build type.
  set_source_files_properties(src/dlib_landmark_detector.cpp src/dlib_face_detector.cpp
                              PROPERTIES COMPILE_OPTIONS "-O3")
else()
  target_sources(myoface_platform_input PRIVATE src/dlib_landmark_detector_absent.cpp
                 src/shape_model_compiler_absent.cpp)
endif()

# The compact model the package installs (built from Debian's dlib model at build time,
# see MyofaceLandmarkModel.cmake); the default model when the file exists.
set(MYOFACE_INSTALLED_LANDMARK_MODEL "${CMAKE_INSTALL_FULL_DATADIR}/myoface/face68.myl")
set_source_files_properties(src/landmark_model_path.cpp PROPERTIES COMPILE_DEFINITIONS
                            "MYOFACE_INSTALLED_LANDMARK_MODEL=\"${MYOFACE_INSTALLED_LANDMARK_MODEL}\"")

install(TARGETS myoface_platform_input EXPORT myofaceTargets)
