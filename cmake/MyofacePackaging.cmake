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
