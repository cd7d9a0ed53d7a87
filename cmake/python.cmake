# The Python package gnssray (python/gnssray, docs/python.md): the nanobind extension module
# gnssray._gnssray linked against the static library built here (so ctest's Python tests reuse
# it), its type stubs (nanobind's stubgen) and the package's pure-Python files, laid out in
# <build>/python/gnssray so that PYTHONPATH=<build>/python imports it. `pip install .`
# (pyproject.toml, scikit-build-core) runs this same file and installs component "python".
#
# nanobind comes from PyPI: scripts/setup.sh installs it into the virtual environment
# /opt/gnssray-venv (GNSSRAY_VENV), which is used here unless Python_EXECUTABLE is given.
# Without nanobind (or Python's headers) the module is skipped with a message.
option(GNSSRAY_PYTHON "Build the Python module gnssray._gnssray (needs Python headers and nanobind)" ON)
set(GNSSRAY_PYTHON_BUILT OFF)
if(NOT GNSSRAY_PYTHON)
  return()
endif()
if(GNSSRAY_SANITIZE OR GNSSRAY_BUILD_FUZZ)
  # An instrumented module could only be loaded by an interpreter started with the sanitizer
  # runtime preloaded; the Release build tests the bindings.
  message(STATUS "gnssray: Python module skipped in the sanitizer and fuzz builds")
  return()
endif()

if(NOT DEFINED Python_EXECUTABLE AND NOT SKBUILD)
  if(DEFINED ENV{GNSSRAY_VENV})
    set(_gnssray_venv $ENV{GNSSRAY_VENV})
  else()
    set(_gnssray_venv /opt/gnssray-venv)
  endif()
  if(EXISTS ${_gnssray_venv}/bin/python)
    set(Python_EXECUTABLE ${_gnssray_venv}/bin/python)
  endif()
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(STATUS "gnssray: Python module skipped: no Python interpreter with headers (scripts/setup.sh "
    "installs python3-dev)")
  return()
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -m nanobind --cmake_dir
  OUTPUT_VARIABLE _gnssray_nanobind_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _gnssray_nb_rc)
if(NOT _gnssray_nb_rc EQUAL 0)
  message(STATUS "gnssray: Python module skipped: nanobind is not installed for ${Python_EXECUTABLE} "
    "(scripts/setup.sh installs it into /opt/gnssray-venv)")
  return()
endif()
find_package(nanobind CONFIG PATHS ${_gnssray_nanobind_dir} NO_DEFAULT_PATH)
if(NOT nanobind_FOUND)
  message(STATUS "gnssray: Python module skipped: nanobind's CMake package not found in ${_gnssray_nanobind_dir}")
  return()
endif()
set(GNSSRAY_PYTHON_BUILT ON)
message(STATUS "gnssray: Python module with ${Python_EXECUTABLE} (Python ${Python_VERSION}), nanobind in "
  "${_gnssray_nanobind_dir}")

set(GNSSRAY_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
set(_gnssray_pkg ${GNSSRAY_PYTHON_DIR}/gnssray)
nanobind_add_module(gnssray_python NB_STATIC ${PROJECT_SOURCE_DIR}/python/src/module.cpp)
set_target_properties(gnssray_python PROPERTIES OUTPUT_NAME _gnssray LIBRARY_OUTPUT_DIRECTORY ${_gnssray_pkg})
target_link_libraries(gnssray_python PRIVATE gnssray::gnssray)
target_compile_options(gnssray_python PRIVATE -Wall -Wextra)

# The pure-Python files beside the module, copied at build time so edits reach the tests.
file(GLOB _gnssray_py_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/gnssray/*.py
  ${PROJECT_SOURCE_DIR}/python/gnssray/py.typed)
set(_gnssray_py_copies)
foreach(src IN LISTS _gnssray_py_sources)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${_gnssray_pkg}/${name} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src}
    ${_gnssray_pkg}/${name} DEPENDS ${src} VERBATIM)
  list(APPEND _gnssray_py_copies ${_gnssray_pkg}/${name})
endforeach()
add_custom_target(gnssray_python_files ALL DEPENDS ${_gnssray_py_copies})

# Type stubs from the built module (stubgen imports it from the build tree).
nanobind_add_stub(gnssray_python_stub MODULE gnssray._gnssray OUTPUT ${_gnssray_pkg}/_gnssray.pyi
  PYTHON_PATH ${GNSSRAY_PYTHON_DIR} DEPENDS gnssray_python gnssray_python_files)

# Installed by `pip install .` only: a CMake install (the C++ package) leaves the module out.
if(SKBUILD)
  install(TARGETS gnssray_python LIBRARY DESTINATION gnssray COMPONENT python)
  install(FILES ${_gnssray_pkg}/_gnssray.pyi DESTINATION gnssray COMPONENT python)
endif()

# The C++ reference of bench/python_bench.py (built on request: cmake --build build --target
# python_bench_helper).
if(GNSSRAY_BUILD_BENCH)
  add_executable(python_bench_helper EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/bench/python_bench_helper.cpp)
  target_compile_options(python_bench_helper PRIVATE ${GNSSRAY_WARNINGS})
  target_link_libraries(python_bench_helper PRIVATE gnssray::gnssray)
  set_target_properties(python_bench_helper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
