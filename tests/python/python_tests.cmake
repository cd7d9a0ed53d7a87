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

# The module built once more with a signal model of the tests' own (support/foliage_depth_model.cpp),
# and the command built with it (gnssray_with_test_model) as the truth: gnssray.forecast takes the
# model with no change to the bindings (docs/architecture.md, "Where to add").
if(TARGET gnssray_with_test_model)
  set(_gnssray_py_tm ${CMAKE_CURRENT_BINARY_DIR}/python-test-model)
  nanobind_add_module(gnssray_python_test_model NB_STATIC ${PROJECT_SOURCE_DIR}/python/src/module.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/support/foliage_depth_model.cpp)
  set_target_properties(gnssray_python_test_model PROPERTIES OUTPUT_NAME _gnssray
    LIBRARY_OUTPUT_DIRECTORY ${_gnssray_py_tm}/gnssray)
  target_link_libraries(gnssray_python_test_model PRIVATE gnssray::gnssray)
  add_custom_command(TARGET gnssray_python_test_model POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/python/gnssray ${_gnssray_py_tm}/gnssray)
  add_test(NAME python_test_model
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${_gnssray_py_tm} GNSSRAY_CLI=$<TARGET_FILE:gnssray_with_test_model>
      GNSSRAY_PY_WORK=${_gnssray_py_work} PYTHONDONTWRITEBYTECODE=1
      ${Python_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_model_registry.py)
  set_tests_properties(python_test_model PROPERTIES FIXTURES_REQUIRED gnssray_python_demo LABELS "python" TIMEOUT 600)
endif()
