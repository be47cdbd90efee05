# `cmake --install`: the library (headers, archive and the CMake package that gives
# staircase::staircase to find_package(staircase)), and, with the CLI, the executable with the
# scripts and studies it runs (found next to it, in share/staircase, see apps/staircase/study_files.cpp).
include(CMakePackageConfigHelpers)
set(STAIRCASE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/staircase)
# staircase_options and staircase_suitesparse go with the library: it links them (the first for
# its flags only, a consumer gets nothing from it but the sanitizer's link flags where it is on).
install(TARGETS staircase staircase_options staircase_suitesparse EXPORT staircaseTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/staircase DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT staircaseTargets NAMESPACE staircase:: DESTINATION ${STAIRCASE_CMAKE_DIR})
configure_package_config_file(cmake/staircaseConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/staircaseConfig.cmake
                              INSTALL_DESTINATION ${STAIRCASE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/staircaseConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/staircaseConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/staircaseConfigVersion.cmake
        DESTINATION ${STAIRCASE_CMAKE_DIR})
if(STAIRCASE_BUILD_CLI)
  install(TARGETS staircase_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY scripts studies DESTINATION ${CMAKE_INSTALL_DATADIR}/staircase)
endif()
