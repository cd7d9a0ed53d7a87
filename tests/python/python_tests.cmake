# The Python package's tests (pytest through ctest, label "python"), against the module built in
# this tree (cmake/python.cmake) and the gnssray command as the independent truth. Without the
# module (no nanobind or Python headers) one test reports the skip and why.
if(NOT GNSSRAY_PYTHON_BUILT OR NOT TARGET gnssray_cli)
  add_test(NAME python_tests_skipped
    COMMAND sh -c "echo 'SKIP: the Python module gnssray._gnssray was not built (GNSSRAY_PYTHON off, or no nanobind: run scripts/setup.sh)'; exit 77")
  set_tests_properties(python_tests_skipped PROPERTIES SKIP_RETURN_CODE 77 LABELS "python")
  return()
endif()

set(_gnssray_py_work ${CMAKE_CURRENT_BINARY_DIR}/python-work)
set(_gnssray_py_env PYTHONPATH=${GNSSRAY_PYTHON_DIR} GNSSRAY_CLI=$<TARGET_FILE:gnssray_cli>
  GNSSRAY_PY_WORK=${_gnssray_py_work} PYTHONDONTWRITEBYTECODE=1)
add_test(NAME python_demo_map
  COMMAND ${CMAKE_COMMAND} -E env ${_gnssray_py_env}
    ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/make_demo_map.py ${_gnssray_py_work})
set_tests_properties(python_demo_map PROPERTIES FIXTURES_SETUP gnssray_python_demo LABELS "python")
foreach(suite IN ITEMS cast forecast errors dask orbit_sources)
  add_test(NAME python_${suite}
    COMMAND ${CMAKE_COMMAND} -E env ${_gnssray_py_env}
      ${Python_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
  set_tests_properties(python_${suite} PROPERTIES FIXTURES_REQUIRED gnssray_python_demo LABELS "python" TIMEOUT 600)
endforeach()
# The Dask tests start two worker processes; run them alone so the 2-core machine is not oversubscribed.
set_tests_properties(python_dask PROPERTIES RUN_SERIAL ON)
