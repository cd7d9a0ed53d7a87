# One GoogleTest executable per module (tests/<module>/*.cpp), labelled "unit"; tests that read
# ../shared/data are labelled "data" by the test itself skipping when the folder is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

# Real public data lives beside the repository, never inside it.
get_filename_component(GNSSRAY_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
set(GNSSRAY_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(GNSSRAY_CLI_PATH $<TARGET_FILE:gnssray_cli>)
configure_file(test_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/gen/test_config.hpp @ONLY)

add_library(gnssray_testsupport INTERFACE)
target_include_directories(gnssray_testsupport INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR})

# Tests may use any module (they build scenes, maps and orbits to check a lower module against),
# so they link the whole library; the module graph binds the library's own sources.
get_property(GNSSRAY_TEST_MODULES GLOBAL PROPERTY GNSSRAY_MODULES)

# The test sources all parse GoogleTest, Eigen and the same standard headers; one precompiled
# header, built with the first test executable, serves them all (they share their compile flags),
# which takes about a quarter off each test file's compile. Off under a compiler launcher such as
# ccache, which does not cache PCH users reliably (.ci/run builds without one).
option(GNSSRAY_TEST_PCH "Precompile the third-party headers the test executables share" ON)
set(GNSSRAY_TEST_PCH_OWNER "")
function(gnssray_test_flags target)
  target_compile_options(${target} PRIVATE ${GNSSRAY_WARNINGS})
  if(GNSSRAY_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # With -fsanitize at -O1, GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s <regex>
    # (std::function moved in _NFA::_M_insert_subexpr_*, used by the tests' output checks), a
    # false positive of the instrumentation; the Release build keeps the warning as an error.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  target_link_libraries(${target} PRIVATE gnssray::gnssray gnssray_testsupport GTest::gtest GTest::gtest_main
    Dep::nlohmann_json) # tests read JSON back through src/core/json.hpp
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  if(TARGET gnssray_cli)
    add_dependencies(${target} gnssray_cli)
    target_compile_definitions(${target} PRIVATE GNSSRAY_CLI="$<TARGET_FILE:gnssray_cli>")
  endif()
  if(NOT GNSSRAY_TEST_PCH OR CMAKE_CXX_COMPILER_LAUNCHER)
    return()
  endif()
  if(GNSSRAY_TEST_PCH_OWNER)
    target_precompile_headers(${target} REUSE_FROM ${GNSSRAY_TEST_PCH_OWNER})
  else()
    target_precompile_headers(${target} PRIVATE
      <algorithm> <array> <cmath> <cstdint> <filesystem> <fstream> <map> <memory> <optional> <random> <set>
      <sstream> <string> <vector> <Eigen/Geometry> <gtest/gtest.h>)
    set(GNSSRAY_TEST_PCH_OWNER ${target} PARENT_SCOPE)
  endif()
endfunction()

foreach(module IN LISTS GNSSRAY_TEST_MODULES)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT test_sources)
    continue()
  endif()
  add_executable(test_${module} ${test_sources})
  gnssray_test_flags(test_${module})
  gtest_discover_tests(test_${module} PROPERTIES LABELS "unit;${module}" DISCOVERY_TIMEOUT 60)
endforeach()
# The sky-plot tests decode PNGs with cairo's own reader.
if(TARGET test_reception)
  target_link_libraries(test_reception PRIVATE Dep::cairo)
endif()

# A signal model defined outside the library (support/foliage_depth_model.cpp) reaches the sweeps
# (test_forecast), the command (gnssray_with_test_model: the command's own objects plus that file)
# and Python (python/python_tests.cmake) with no change to any of them.
if(TARGET test_forecast)
  target_sources(test_forecast PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/foliage_depth_model.cpp)
endif()
if(TARGET gnssray_commands)
  add_executable(gnssray_with_test_model ${PROJECT_SOURCE_DIR}/apps/main.cpp $<TARGET_OBJECTS:gnssray_commands>
    ${CMAKE_CURRENT_SOURCE_DIR}/support/foliage_depth_model.cpp)
  target_compile_options(gnssray_with_test_model PRIVATE ${GNSSRAY_WARNINGS})
  target_link_libraries(gnssray_with_test_model PRIVATE gnssray::gnssray)
  set_target_properties(gnssray_with_test_model PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
# Code outside the model files asks a model what it can do, never which model it is.
add_test(NAME build_no_casts_to_concrete_models
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/boundary/no_model_casts.cmake)
set_tests_properties(build_no_casts_to_concrete_models PROPERTIES LABELS "build")

if(TARGET gnssray_cli)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_tests.cmake)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/python/python_tests.cmake) # pytest, label "python" (docs/python.md)

# Module boundaries (src/modules.cmake): a file compiled as part of voxel that includes a forecast
# header must fail to build, and the control (own, lower and private headers) must build. Both
# build targets of this build tree, so they take a lock against each other.
foreach(check IN ITEMS voxel_includes_forecast voxel_includes_lidar)
  add_library(boundary_${check} OBJECT EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/boundary/${check}.cpp)
  gnssray_compile_as_module(boundary_${check} voxel)
endforeach()
add_test(NAME build_module_boundary_rejects_upward_include
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DTARGET=boundary_voxel_includes_forecast
    -DEXPECT=failure -DMISSING=gnssray/forecast/forecast.hpp -P ${CMAKE_CURRENT_SOURCE_DIR}/boundary/try_build.cmake)
add_test(NAME build_module_boundary_allows_lower_include
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DTARGET=boundary_voxel_includes_lidar
    -DEXPECT=success -P ${CMAKE_CURRENT_SOURCE_DIR}/boundary/try_build.cmake)
set_tests_properties(build_module_boundary_rejects_upward_include build_module_boundary_allows_lower_include
  PROPERTIES LABELS "build" RESOURCE_LOCK gnssray_build_tree)

# Consumer: a tiny project built against the installed package with find_package(gnssray). With
# the shared data present it also reads a LAZ file, so the installed LAZ decoder is exercised.
set(GNSSRAY_CONSUMER_INPUT "")
if(GNSSRAY_WITH_LAZ AND EXISTS ${GNSSRAY_SHARED_DATA_DIR}/lidar/house.laz)
  set(GNSSRAY_CONSUMER_INPUT ${GNSSRAY_SHARED_DATA_DIR}/lidar/house.laz)
endif()
add_test(NAME consumer_install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix)
set_tests_properties(consumer_install PROPERTIES FIXTURES_SETUP consumer LABELS "package")
add_test(NAME consumer_build
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
    ${CMAKE_CURRENT_BINARY_DIR}/consumer-build --build-generator ${CMAKE_GENERATOR}
    --build-options -DCMAKE_PREFIX_PATH=${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    --test-command gnssray_consumer ${GNSSRAY_CONSUMER_INPUT})
set_tests_properties(consumer_build PROPERTIES FIXTURES_REQUIRED consumer LABELS "package")
add_test(NAME consumer_package_dependencies
  COMMAND ${CMAKE_COMMAND} -DPACKAGE_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix/${CMAKE_INSTALL_LIBDIR}/cmake/gnssray
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_package.cmake)
set_tests_properties(consumer_package_dependencies PROPERTIES FIXTURES_REQUIRED consumer LABELS "package")

# Regression: fixed jobs (the demo at a fixed time, and the autzen end-to-end forecast when the
# shared data is present) compared byte for byte with checked-in outputs.
find_package(Python3 COMPONENTS Interpreter)
if(TARGET gnssray_cli AND Python3_FOUND)
  add_test(NAME regression_outputs_unchanged COMMAND ${Python3_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/regression/regression.py $<TARGET_FILE:gnssray_cli>
    ${CMAKE_CURRENT_BINARY_DIR}/regression ${GNSSRAY_SHARED_DATA_DIR})
  set_tests_properties(regression_outputs_unchanged PROPERTIES LABELS "regression")
endif()
