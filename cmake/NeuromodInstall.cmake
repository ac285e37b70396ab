include(CMakePackageConfigHelpers)
install(TARGETS neuromod_core neuromod neuromod_cli EXPORT neuromodTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/neuromod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs DESTINATION ${CMAKE_INSTALL_DATADIR}/neuromod)
install(EXPORT neuromodTargets NAMESPACE neuromod:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/neuromod)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/neuromodConfig.cmake.in
  ${PROJECT_BINARY_DIR}/neuromodConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/neuromod)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/neuromodConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/neuromodConfig.cmake ${PROJECT_BINARY_DIR}/neuromodConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/neuromod)
