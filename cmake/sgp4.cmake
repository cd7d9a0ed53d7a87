include_guard(GLOBAL)
# SGP4 (vendored in third_party/sgp4): the reference C++ implementation of Vallado, Crawford,
# Hujsak and Kelso, "Revisiting Spacetrack Report #3" (2006), as shipped in the PyPI sgp4 sdist
# (MIT). Debian packages only the Python module (python3-sgp4). Dep::sgp4 puts its folder on the
# include path as a SYSTEM directory: src/orbits/sgp4_vendored.cpp compiles the implementation
# by including SGP4.cpp from there, so the vendored code's warnings are silenced (it is a system
# file to the compiler) while the project's -Werror stays on every other source.
get_filename_component(GNSSRAY_SGP4_DIR ${CMAKE_CURRENT_LIST_DIR}/../third_party/sgp4 ABSOLUTE)
if(NOT TARGET Dep::sgp4)
  add_library(Dep::sgp4 INTERFACE IMPORTED)
  target_include_directories(Dep::sgp4 SYSTEM INTERFACE ${GNSSRAY_SGP4_DIR})
endif()
