# Host-side tools: the `myoface` command line and the libraries behind its subcommands
# (rig source loading and compiling, importers, generator, renderer, glTF export).
find_package(CLI11 REQUIRED)
foreach(part rigc riggen render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

if(TARGET myoface_platform_input AND TARGET myoface_platform_sinks AND TARGET myoface_render)
  add_subdirectory(run)
endif()

# Every tools/cli/cmd_*.cpp is one subcommand; they self-register (see cli/command.h).
file(GLOB MYOFACE_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/cmd_*.cpp)
# Subcommands whose libraries this configuration does not build are left out (a core-only
# build, -DMYOFACE_BUILD_PLATFORM=OFF, still gets compile/deform/render/inspect/...).
if(NOT TARGET myoface_run)
  # `run` needs the platform layer and the renderer; a core-only build has no main job.
  list(FILTER MYOFACE_CLI_COMMANDS EXCLUDE REGEX "cmd_(run|calibrate|bench)\\.cpp$")
endif()
if(NOT TARGET myoface_platform_input)
  list(FILTER MYOFACE_CLI_COMMANDS EXCLUDE REGEX "cmd_(cameras|detect|compile_landmarks|eval_real)\\.cpp$")
endif()
if(NOT TARGET myoface_platform_sinks)
  list(FILTER MYOFACE_CLI_COMMANDS EXCLUDE REGEX "cmd_receive\\.cpp$")
endif()
add_executable(myoface cli/main.cpp cli/output_paths.cpp cli/solver_overrides.cpp
               ${MYOFACE_CLI_COMMANDS})
target_compile_definitions(myoface PRIVATE MYOFACE_VERSION="${PROJECT_VERSION}"
  MYOFACE_BENCH_PHOTO_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/myoface/bench-face.png")
target_include_directories(myoface PRIVATE cli)
find_package(nlohmann_json 3.9 REQUIRED)
target_link_libraries(myoface PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json myoface_rig_host
                                      myoface_solver_host myoface_warnings)
# Libraries the subcommands need, linked only when their folder exists in this build.
foreach(lib myoface_rigc myoface_riggen myoface_render myoface_platform_input myoface_platform_sinks
            myoface_run)
  if(TARGET ${lib})
    target_link_libraries(myoface PRIVATE ${lib})
  endif()
endforeach()
# `eval-real`'s units beside its command file (cli/eval_real_*.h are private to it).
if(TARGET myoface_platform_input)
  target_sources(myoface PRIVATE cli/eval_real_evaluator.cpp cli/eval_real_photos.cpp
                 cli/eval_real_reading_fit.cpp cli/eval_real_report.cpp
                 cli/eval_real_synthetic_people.cpp)
endif()
# `bench` counts allocations with this operator new.
if(TARGET myoface_run)
  target_sources(myoface PRIVATE cli/new_counter.cpp)
endif()
# The `--rig FILE` helper every rig subcommand shares, with the compiled-in default rig.
if(TARGET myoface_rigc AND TARGET myoface_default_rig)
  target_sources(myoface PRIVATE cli/rig_loading.cpp cli/contraction_args.cpp)
  target_link_libraries(myoface PRIVATE myoface_rigc myoface_default_rig)
endif()
install(TARGETS myoface RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT program)
# man pages generated from the built CLI's own --help (myoface(1), myoface-<command>(1)).
include(MyofaceManPages)

# The compact landmark model, built from Debian's dlib model at build time by the
# `compile-landmarks` just built, installed as <datadir>/myoface/face68.myl (the default
# model when present: platform::DefaultLandmarkModel()). About 2 s natively. Cross builds
# skip it by default (the compiler would run under QEMU); their packages then fall back to
# the dlib model, and `myoface compile-landmarks` on the board builds the file.
if(CMAKE_CROSSCOMPILING)
  set(_myoface_build_model_default OFF)
else()
  set(_myoface_build_model_default ON)
endif()
option(MYOFACE_BUILD_LANDMARK_MODEL "Build and install the compact landmark model (face68.myl)"
       ${_myoface_build_model_default})
if(MYOFACE_BUILD_LANDMARK_MODEL AND MYOFACE_WITH_DLIB AND TARGET myoface_platform_input
   AND EXISTS "${MYOFACE_DLIB_MODEL}")
  set(MYOFACE_COMPACT_MODEL ${CMAKE_BINARY_DIR}/face68.myl)
  add_custom_command(OUTPUT ${MYOFACE_COMPACT_MODEL}
    COMMAND myoface compile-landmarks "${MYOFACE_DLIB_MODEL}" -o ${MYOFACE_COMPACT_MODEL}
    DEPENDS myoface "${MYOFACE_DLIB_MODEL}"
    COMMENT "Compiling the compact landmark model from ${MYOFACE_DLIB_MODEL}"
    VERBATIM)
  add_custom_target(myoface_landmark_model ALL DEPENDS ${MYOFACE_COMPACT_MODEL})
  install(FILES ${MYOFACE_COMPACT_MODEL} DESTINATION ${CMAKE_INSTALL_DATADIR}/myoface
          COMPONENT program)
endif()

# `myoface bench` makes its clip from a face photo: the public-domain NASA astronaut
# portrait python3-skimage ships, installed beside the model when present at build time.
set(MYOFACE_BENCH_PHOTO_SOURCE "/usr/lib/python3/dist-packages/skimage/data/astronaut.png")
if(EXISTS "${MYOFACE_BENCH_PHOTO_SOURCE}" AND TARGET myoface_run)
  install(FILES "${MYOFACE_BENCH_PHOTO_SOURCE}" DESTINATION ${CMAKE_INSTALL_DATADIR}/myoface
          RENAME bench-face.png)
endif()
