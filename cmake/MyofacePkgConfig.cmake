# pkg-config files for the installed libraries (component `dev`), one per library:
#   myoface-<lib>.pc   Libs: -lmyoface_<lib>, Requires: the libraries it links
#                      (myoface-solver-host and myoface-rig-host: the host-only
#                      libraries myoface_solver_host and myoface_rig_host)
#   myoface.pc         the runtime path with the compiled-in default rig (runtime + solver +
#                      default_rig): what a program that loads and poses the default rig needs
# prefix is derived from ${pcfiledir}, so the files stay right wherever the tree is
# installed or moved (`cmake --install --prefix X`, a DESTDIR staging, an unpacked .deb).
# The libraries are static: their own dependencies go in Requires/Libs (not .private), so
# a plain `pkg-config --cflags --libs myoface` links.

set(pc_dir "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
# "../../.." for lib/<triple>/pkgconfig, "../.." for lib/pkgconfig.
file(RELATIVE_PATH pc_to_prefix "/prefix/${pc_dir}" "/prefix")
string(REGEX REPLACE "/$" "" pc_to_prefix "${pc_to_prefix}")

# myoface_pkg_config(NAME DESCRIPTION [LIBS -l...] [REQUIRES pkg...])
function(myoface_pkg_config name description)
  cmake_parse_arguments(PC "" "" "LIBS;REQUIRES" ${ARGN})
  list(JOIN PC_LIBS " " libs)
  list(JOIN PC_REQUIRES ", " requires)
  set(text "prefix=\${pcfiledir}/${pc_to_prefix}\n")
  string(APPEND text "libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}\n")
  string(APPEND text "includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}\n\n")
  string(APPEND text "Name: ${name}\nDescription: ${description}\nVersion: ${PROJECT_VERSION}\n")
  if(requires)
    string(APPEND text "Requires: ${requires}\n")
  endif()
  if(libs)
    string(APPEND text "Libs: -L\${libdir} ${libs}\n")
  endif()
  string(APPEND text "Cflags: -I\${includedir}\n")
  file(WRITE "${PROJECT_BINARY_DIR}/pkgconfig/${name}.pc" "${text}")
  install(FILES "${PROJECT_BINARY_DIR}/pkgconfig/${name}.pc" DESTINATION "${pc_dir}")
endfunction()

# Versioned so a newer myoface-dev is never mixed with an older one's pieces.
set(pc_self "= ${PROJECT_VERSION}")
if(TARGET myoface_core)
  myoface_pkg_config(myoface-core "myoface base types (Status, landmarks, face state)"
                     LIBS -lmyoface_core)
  set(core_req "myoface-core ${pc_self}")
endif()
myoface_pkg_config(myoface-solver
  "myoface solver: landmarks to Waters muscle contractions, head pose, expressions"
  LIBS -lmyoface_solver REQUIRES ${core_req})
# Host only (never on the board): expression-reading fits, synthetic accuracy evaluation.
myoface_pkg_config(myoface-solver-host
  "myoface host solver tools: expression-reading fits, synthetic accuracy evaluation"
  LIBS -lmyoface_solver_host REQUIRES "myoface-solver ${pc_self}")
myoface_pkg_config(myoface-runtime
  "myoface runtime: compiled face rigs, influence tables, deformation"
  LIBS -lmyoface_runtime REQUIRES "myoface-solver ${pc_self}")
# Host only (never on the board): rig source form, validation, compiler, whole-file I/O.
myoface_pkg_config(myoface-rig-host
  "myoface host rig tools: source rigs, validation, compilation to .myo, whole-file I/O"
  LIBS -lmyoface_rig_host REQUIRES "myoface-runtime ${pc_self}")
if(TARGET myoface_default_rig)
  myoface_pkg_config(myoface-default-rig "myoface's default face rig, compiled in as bytes"
                     LIBS -lmyoface_default_rig REQUIRES ${core_req})
  myoface_pkg_config(myoface
    "myoface runtime path with the default rig (runtime, solver, default rig)"
    REQUIRES "myoface-runtime ${pc_self}" "myoface-default-rig ${pc_self}")
endif()
if(TARGET myoface_shape_model)
  myoface_pkg_config(myoface-shape-model
    "myoface compact landmark model (.myl): loader and predictor, standard library only"
    LIBS -lmyoface_shape_model REQUIRES "myoface-runtime ${pc_self}" zlib)
endif()
if(TARGET myoface_platform_input AND TARGET myoface_platform_sinks)
  set(platform_req "myoface-solver ${pc_self}" "myoface-shape-model ${pc_self}"
                   "myoface-rig-host ${pc_self}" stb zlib)
  if(MYOFACE_WITH_LIBCAMERA)
    list(APPEND platform_req libcamera)
  endif()
  if(MYOFACE_WITH_DLIB)
    list(APPEND platform_req dlib-1)
  endif()
  myoface_pkg_config(myoface-platform
    "myoface platform: frame sources (stills, Y4M, libcamera), dlib landmarks, UDP/CSV/FAP sinks"
    LIBS -lmyoface_platform_input -lmyoface_platform_sinks REQUIRES ${platform_req})
endif()
if(TARGET myoface_pipeline)
  myoface_pkg_config(myoface-pipeline "myoface frame pipeline: source to landmarks to sinks"
                     LIBS -lmyoface_pipeline
                     REQUIRES "myoface-runtime ${pc_self}" "myoface-platform ${pc_self}")
endif()
