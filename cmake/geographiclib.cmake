include_guard(GLOBAL)
# Debian ships GeographicLib's find module outside CMake's default module path.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
if(NOT TARGET Dep::geographiclib)
  add_library(Dep::geographiclib INTERFACE IMPORTED)
  target_include_directories(Dep::geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(Dep::geographiclib INTERFACE ${GeographicLib_LIBRARIES})
endif()
