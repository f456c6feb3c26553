include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS sonarmap_core sonarmap_engine sonarmap_io sonarmap_eval sonarmap_sim sonarmap sonarmap_warnings sonarmap_sanitizers
        EXPORT sonarmapTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS sonarmap_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/sonarmap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h"
        PATTERN "detail" EXCLUDE)  # internal headers (parser types: io/detail/yaml_fields.h, …)
install(EXPORT sonarmapTargets NAMESPACE sonarmap:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sonarmap)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sonarmapConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/sonarmapConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sonarmap)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sonarmapConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sonarmapConfig.cmake ${PROJECT_BINARY_DIR}/sonarmapConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sonarmap)
