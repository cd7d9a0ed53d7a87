# One static library; each module is a folder of sources under src/<module>/ with its public
# header in include/gnssray/<module>/. New files in a module folder are picked up by the glob.
set(GNSSRAY_MODULES core time geodesy orbits nav lidar voxel raycast scene forecast)

set(GNSSRAY_SOURCES)
foreach(module IN LISTS GNSSRAY_MODULES)
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  list(APPEND GNSSRAY_SOURCES ${module_sources})
endforeach()

add_library(gnssray STATIC ${GNSSRAY_SOURCES})
add_library(gnssray::gnssray ALIAS gnssray)
target_compile_features(gnssray PUBLIC cxx_std_20)
target_compile_options(gnssray PRIVATE ${GNSSRAY_WARNINGS})
target_include_directories(gnssray
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Eigen types appear in the public headers; the rest stays behind the library's own types.
target_link_libraries(gnssray
  PUBLIC Dep::eigen
  PRIVATE Dep::geographiclib Dep::zlib Dep::tbb Dep::proj Dep::pcl Dep::octomap Dep::cairo $<$<BOOL:${GNSSRAY_WITH_LAZ}>:Dep::laz>)
set_target_properties(gnssray PROPERTIES EXPORT_NAME gnssray)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/gnssray_version.h.in ${CMAKE_CURRENT_BINARY_DIR}/gnssray_version.h @ONLY)
target_include_directories(gnssray PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

# The forecast viewer page is kept as a plain HTML file and embedded as a string at build time.
set(GNSSRAY_VIEWER_HTML ${CMAKE_CURRENT_SOURCE_DIR}/forecast/viewer.html)
set(GNSSRAY_VIEWER_CPP ${CMAKE_CURRENT_BINARY_DIR}/viewer_html.cpp)
add_custom_command(OUTPUT ${GNSSRAY_VIEWER_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${GNSSRAY_VIEWER_HTML} -DOUT=${GNSSRAY_VIEWER_CPP} -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${GNSSRAY_VIEWER_HTML} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the forecast viewer page")
target_sources(gnssray PRIVATE ${GNSSRAY_VIEWER_CPP})
