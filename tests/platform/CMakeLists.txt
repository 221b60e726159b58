# Platform input tests: frame sources, landmark files, camera frame logic, dlib detector.
if(NOT TARGET myoface_platform_input)
  return()
endif()
find_program(MYOFACE_FFMPEG_EXECUTABLE ffmpeg)
if(NOT MYOFACE_FFMPEG_EXECUTABLE)
  set(MYOFACE_FFMPEG_EXECUTABLE "")  # tests that need ffmpeg skip
endif()

function(myoface_platform_test name)
  foreach(src ${ARGN})
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
      return()  # a test file not written yet must not break everyone's configure
    endif()
  endforeach()
  myoface_add_test(${name} ${ARGN} LIBS myoface_platform_input myoface_test_alloc LABELS platform)
  target_compile_definitions(${name} PRIVATE MYOFACE_FFMPEG="${MYOFACE_FFMPEG_EXECUTABLE}")
endfunction()

myoface_platform_test(test_y4m_source y4m_source_test.cpp)
# The stoppable reader is internal to the input library: its header is in src/.
myoface_platform_test(test_fd_reader fd_reader_test.cpp)
if(TARGET test_fd_reader)
  target_include_directories(test_fd_reader PRIVATE ${PROJECT_SOURCE_DIR}/platform/input/src)
endif()
myoface_platform_test(test_image_source image_source_test.cpp image_format_test.cpp frame_source_factory_test.cpp)
myoface_platform_test(test_landmark_files landmark_files_test.cpp)
myoface_platform_test(test_camera_frame camera_frame_test.cpp frame_recycler_test.cpp camera_source_test.cpp)
myoface_platform_test(test_dlib_detector dlib_detector_test.cpp)
if(TARGET test_dlib_detector)
  target_link_libraries(test_dlib_detector PRIVATE myoface_runtime)  # PupilLocator
endif()

if(MYOFACE_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_input.cpp)
  add_executable(bench_input bench_input.cpp)
  target_link_libraries(bench_input PRIVATE myoface_platform_input benchmark::benchmark myoface_warnings)
  target_compile_definitions(bench_input PRIVATE MYOFACE_FFMPEG="${MYOFACE_FFMPEG_EXECUTABLE}"
                                                 MYOFACE_DLIB_MODEL="${MYOFACE_DLIB_MODEL}"
                                                 MYOFACE_COMPACT_MODEL="${CMAKE_BINARY_DIR}/face68.myl")
  if(TARGET myoface_landmark_model)
    add_dependencies(bench_input myoface_landmark_model)
  endif()
endif()

# The compact landmark model against dlib itself (compiles Debian's model at test time).
if(MYOFACE_WITH_DLIB)
  myoface_platform_test(test_shape_model shape_model_test.cpp)
  if(TARGET test_shape_model)
    find_package(dlib REQUIRED)
    find_package(ZLIB REQUIRED)
    target_link_libraries(test_shape_model PRIVATE dlib::dlib ZLIB::ZLIB)
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/shape_model_test)
    target_compile_definitions(test_shape_model PRIVATE
                               MYOFACE_BUILT_COMPACT_MODEL="${CMAKE_BINARY_DIR}/face68.myl"
                               MYOFACE_SHAPE_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/shape_model_test")
    if(CMAKE_CROSSCOMPILING)
      target_compile_definitions(test_shape_model PRIVATE MYOFACE_TEST_CROSS_BUILD=1)
    endif()
    if(TARGET myoface_landmark_model)
      add_dependencies(test_shape_model myoface_landmark_model)
    endif()
    # dlib's reference predictor runs in this file: optimised, as in the detector.
    set_source_files_properties(shape_model_test.cpp PROPERTIES COMPILE_OPTIONS "-O2")
  endif()
endif()
