# SPDX-License-Identifier: MIT
# Installation: headers, libraries, the tool, a CMake package
# (find_package(accelcal CONFIG)) with a version file, and a pkg-config file.
include(CMakePackageConfigHelpers)

set(ACCELCAL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/accelcal)

install(DIRECTORY include/accelcal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING
        PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/include/accelcal/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/accelcal)

get_property(ACCELCAL_EXPORTED_TARGETS GLOBAL PROPERTY ACCELCAL_EXPORTED_TARGETS)
install(
  TARGETS ${ACCELCAL_EXPORTED_TARGETS}
  EXPORT accelcalTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(
  EXPORT accelcalTargets
  NAMESPACE accelcal::
  DESTINATION ${ACCELCAL_CMAKE_DIR})

configure_package_config_file(cmake/accelcalConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/accelcalConfig.cmake
                              INSTALL_DESTINATION ${ACCELCAL_CMAKE_DIR})
# The core is header-only and the libraries are static, so a consumer built
# for another architecture can still use the headers: ARCH_INDEPENDENT is
# not set because the static libraries are architecture-specific.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/accelcalConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/accelcalConfig.cmake
              ${PROJECT_BINARY_DIR}/accelcalConfigVersion.cmake
        DESTINATION ${ACCELCAL_CMAKE_DIR})

# pkg-config: the core (Eigen only) as accelcal; host libraries are for
# CMake users, because their Ceres dependency has no pkg-config file.
configure_file(cmake/accelcal.pc.in ${PROJECT_BINARY_DIR}/accelcal.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/accelcal.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
