# Installs the static library, its headers, and a relocatable CMake package so that users write
# find_package(gnssray) and link gnssray::gnssray.
#
# The package finds exactly what libgnssray.a links: the PUBLIC and LINK dependencies of the
# modules (src/modules.cmake). COMPILE (header-only) dependencies and the benchmarks' peers
# (Embree) are neither installed nor looked for. Each such dependency's wrapper cmake/<name>.cmake
# is installed beside the config with its find_package calls turned into find_dependency, so a
# consumer missing one gets `gnssray not found` naming the package instead of a hard stop.
include(CMakePackageConfigHelpers)

set(GNSSRAY_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gnssray)
set(GNSSRAY_PACKAGE_STAGE ${CMAKE_CURRENT_BINARY_DIR}/package)

install(TARGETS gnssray EXPORT gnssrayTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/gnssray DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT gnssrayTargets NAMESPACE gnssray:: DESTINATION ${GNSSRAY_PACKAGE_DIR})
export(EXPORT gnssrayTargets NAMESPACE gnssray:: FILE ${CMAKE_CURRENT_BINARY_DIR}/gnssrayTargets.cmake)

gnssray_module_dependencies(GNSSRAY_PACKAGE_DEPENDENCIES PUBLIC LINK)
set(GNSSRAY_PACKAGE_WRAPPERS)
foreach(dep IN LISTS GNSSRAY_PACKAGE_DEPENDENCIES)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GNSSRAY_CMAKE_DIR}/${dep}.cmake)
  file(READ ${GNSSRAY_CMAKE_DIR}/${dep}.cmake text)
  string(REPLACE "find_package(" "find_dependency(" text "${text}")
  string(REGEX REPLACE "(find_dependency\\([^)]*)[ \t]+REQUIRED" "\\1" text "${text}")
  string(PREPEND text "# Installed from cmake/${dep}.cmake with find_package turned into find_dependency.\n")
  file(WRITE ${GNSSRAY_PACKAGE_STAGE}/${dep}.cmake "${text}")
  list(APPEND GNSSRAY_PACKAGE_WRAPPERS ${GNSSRAY_PACKAGE_STAGE}/${dep}.cmake)
endforeach()
list(JOIN GNSSRAY_PACKAGE_DEPENDENCIES " " GNSSRAY_PACKAGE_DEPENDENCY_LIST)

configure_package_config_file(cmake/gnssrayConfig.cmake.in
  ${GNSSRAY_PACKAGE_STAGE}/gnssrayConfig.cmake
  INSTALL_DESTINATION ${GNSSRAY_PACKAGE_DIR})
write_basic_package_version_file(${GNSSRAY_PACKAGE_STAGE}/gnssrayConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)

install(FILES ${GNSSRAY_PACKAGE_STAGE}/gnssrayConfig.cmake ${GNSSRAY_PACKAGE_STAGE}/gnssrayConfigVersion.cmake
  ${GNSSRAY_PACKAGE_WRAPPERS}
  DESTINATION ${GNSSRAY_PACKAGE_DIR})
