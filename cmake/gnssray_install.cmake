# Installs the static library, its headers, and a relocatable CMake package so that users write
# find_package(gnssray) and link gnssray::gnssray.
include(CMakePackageConfigHelpers)

set(GNSSRAY_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gnssray)

install(TARGETS gnssray EXPORT gnssrayTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/gnssray DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT gnssrayTargets NAMESPACE gnssray:: DESTINATION ${GNSSRAY_CMAKE_DIR})
export(EXPORT gnssrayTargets NAMESPACE gnssray:: FILE ${CMAKE_CURRENT_BINARY_DIR}/gnssrayTargets.cmake)

configure_package_config_file(cmake/gnssrayConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gnssrayConfig.cmake
  INSTALL_DESTINATION ${GNSSRAY_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gnssrayConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)

# The dependency wrappers are installed beside the config, which includes them: the static
# library's link interface names Dep:: targets that the consumer must be able to resolve.
file(GLOB GNSSRAY_DEP_FILES ${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake)
list(FILTER GNSSRAY_DEP_FILES EXCLUDE REGEX "(gnssray_install|embed_text)\\.cmake$")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gnssrayConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/gnssrayConfigVersion.cmake
  ${GNSSRAY_DEP_FILES}
  DESTINATION ${GNSSRAY_CMAKE_DIR})
