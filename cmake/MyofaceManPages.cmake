# Man pages for the `myoface` CLI, generated at build time from the built binary's own
# --help (cmake/make-man-pages.sh, Debian's help2man): myoface(1) and one
# myoface-<command>(1) per subcommand, installed with the program (component `program`).
# Included by tools/CMakeLists.txt after the `myoface` target. Without help2man the build
# has no man pages (said at configure time) and the packages' lintian check fails.
find_program(MYOFACE_HELP2MAN help2man)
if(NOT MYOFACE_HELP2MAN)
  message(STATUS "myoface man pages: help2man not found, no man pages (apt-get install help2man)")
  return()
endif()
set(man_dir "${PROJECT_BINARY_DIR}/man/man1")
# CMAKE_CROSSCOMPILING_EMULATOR is the cross toolchain's qemu command (a list), if any.
add_custom_command(
  OUTPUT "${man_dir}/myoface.1.gz"
  COMMAND "${PROJECT_SOURCE_DIR}/cmake/make-man-pages.sh" "${man_dir}" "${PROJECT_VERSION}"
          "$<TARGET_FILE:myoface>" ${CMAKE_CROSSCOMPILING_EMULATOR}
  DEPENDS myoface "${PROJECT_SOURCE_DIR}/cmake/make-man-pages.sh"
  COMMENT "Generating man pages from myoface --help (help2man)"
  VERBATIM)
add_custom_target(myoface_man_pages ALL DEPENDS "${man_dir}/myoface.1.gz")
install(DIRECTORY "${man_dir}" DESTINATION "${CMAKE_INSTALL_MANDIR}" COMPONENT program)
