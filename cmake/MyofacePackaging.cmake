# What `cmake --install` and the .deb packages ship, and for whom:
#   component `program` -> package `myoface`:     the CLI, its man pages, the example and
#                                                 service config, the systemd unit, docs;
#   component `dev`     -> package `myoface-dev`: headers, static libraries, the CMake
#                                                 package (find_package(myoface)) and one
#                                                 pkg-config file per library.
# Every install() without a COMPONENT is `dev` (CMAKE_INSTALL_DEFAULT_COMPONENT_NAME in the
# top-level CMakeLists.txt), so the library folders need not know about packaging.

# --- CMake package --------------------------------------------------------------------
# Exported names follow the folder: myoface::solver, myoface::solver_host (host only:
# expression-reading fits, synthetic accuracy evaluation), myoface::runtime,
# myoface::rig_host (host only: rig source form, validation, compiler, whole-file I/O),
# myoface::default_rig,
# myoface::shape_model (the compact landmark model), myoface::platform_input,
# myoface::platform_sinks (myoface::platform = both), and any
# later library named myoface_<x> becomes myoface::<x>. myoface_warnings is exported only
# because static libraries carry their private links; it is build-internal.
set(MYOFACE_EXPORTED_LIBS "")
foreach(lib core solver solver_host runtime rig_host default_rig pipeline shape_model platform_input platform_sinks
            platform)
  if(TARGET myoface_${lib})
    set_target_properties(myoface_${lib} PROPERTIES EXPORT_NAME ${lib})
    list(APPEND MYOFACE_EXPORTED_LIBS ${lib})
  endif()
endforeach()
set_target_properties(myoface_warnings PROPERTIES EXPORT_NAME internal_warnings)
# What the exported static libraries link privately, so the config file finds them again.
set(MYOFACE_CONFIG_WITH_STB OFF)
set(MYOFACE_CONFIG_WITH_LIBCAMERA OFF)
set(MYOFACE_CONFIG_WITH_DLIB OFF)
set(MYOFACE_CONFIG_WITH_ZLIB OFF)
if(TARGET myoface_shape_model)
  set(MYOFACE_CONFIG_WITH_ZLIB ON)
endif()
if(TARGET myoface_platform_input)
  set(MYOFACE_CONFIG_WITH_STB ON)
  set(MYOFACE_CONFIG_WITH_LIBCAMERA ${MYOFACE_WITH_LIBCAMERA})
  set(MYOFACE_CONFIG_WITH_DLIB ${MYOFACE_WITH_DLIB})
endif()
set(cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/myoface)
install(EXPORT myofaceTargets NAMESPACE myoface:: DESTINATION ${cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/myofaceConfig.cmake.in
  ${PROJECT_BINARY_DIR}/myofaceConfig.cmake INSTALL_DESTINATION ${cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/myofaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/myofaceConfig.cmake ${PROJECT_BINARY_DIR}/myofaceConfigVersion.cmake
  DESTINATION ${cmake_dir})

# --- pkg-config -------------------------------------------------------------------------
# One file per library (myoface-solver.pc, ...) and myoface.pc for the runtime path with
# the default rig. Relocatable: prefix is found from the file's own place (${pcfiledir}),
# so an install moved elsewhere, or made with --prefix, still compiles and links. The
# libraries are static, so what they link is in Requires/Libs, not the .private fields.
include(MyofacePkgConfig)

# --- the program --------------------------------------------------------------------------
if(MYOFACE_BUILD_TOOLS)
  install(FILES ${PROJECT_SOURCE_DIR}/tools/deploy/myoface.toml
          DESTINATION ${CMAKE_INSTALL_DATADIR}/myoface/examples COMPONENT program)
  # The service's config and the systemd unit: /etc/myoface and /lib/systemd/system for the
  # /usr prefix (GNUInstallDirs' rule for /etc), else <prefix>/etc/myoface and
  # <prefix>/lib/systemd/system. Decided when installing, from the prefix given then
  # (`cmake --install --prefix X` stays inside X), and the unit names that prefix's paths.
  install(CODE "
    set(unit_in \"${PROJECT_SOURCE_DIR}/tools/deploy/myoface.service.in\")
    set(config \"${PROJECT_SOURCE_DIR}/tools/deploy/myoface.toml\")
    if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
      set(etc_dir /etc/myoface)
      set(unit_dir /lib/systemd/system)
    else()
      set(etc_dir \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}/myoface\")
      set(unit_dir \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
    endif()
    file(READ \"\${unit_in}\" unit)
    string(REPLACE \"@BINDIR@\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\" unit \"\${unit}\")
    string(REPLACE \"@CONFDIR@\" \"\${etc_dir}\" unit \"\${unit}\")
    string(REPLACE \"@DOCDIR@\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\" unit \"\${unit}\")
    file(WRITE \"${PROJECT_BINARY_DIR}/deploy/myoface.service\" \"\${unit}\")
    file(INSTALL DESTINATION \"\${etc_dir}\" TYPE FILE FILES \"\${config}\")
    file(INSTALL DESTINATION \"\${unit_dir}\" TYPE FILE
         FILES \"${PROJECT_BINARY_DIR}/deploy/myoface.service\")
  " COMPONENT program)
  install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
          COMPONENT program)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}
          COMPONENT program)
endif()

# --- Debian packages (CPack) ------------------------------------------------------------
include(MyofaceDebian)
