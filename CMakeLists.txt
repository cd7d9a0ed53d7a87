cmake_minimum_required(VERSION 3.20)
# C is enabled because PCL's config pulls in VTK, whose MPI::MPI_C target needs it.
project(gnssray VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GNSSRAY_WITH_LAZ "Read LAZ files through the Rust crate laz (needs cargo >= 1.68)" ON)
option(GNSSRAY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GNSSRAY_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(GNSSRAY_BUILD_APPS "Build the gnssray command" ${PROJECT_IS_TOP_LEVEL})
option(GNSSRAY_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(GNSSRAY_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
# The module graph (src/modules.cmake) is read here, at the top level, so that the dependencies
# it finds (Dep::<name>) are seen by every directory.
include(gnssray_dependencies)
include(${CMAKE_CURRENT_SOURCE_DIR}/src/modules.cmake)

set(GNSSRAY_FUZZ_COVERAGE "")
if(GNSSRAY_BUILD_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # Every source carries the sanitizers, and what a fuzz binary is made of (the library's modules,
  # src/CMakeLists.txt, and the targets, tests/fuzz) also libFuzzer's coverage instrumentation
  # (GNSSRAY_FUZZ_COVERAGE), so the fuzz targets see inside the whole library. The tests and the
  # command are in no fuzz binary, so they go without it (a compile-time saving only). The
  # tests, apps and library built this way are otherwise the normal ones (the sanitizer runtime
  # provides the coverage callbacks), so one clang build serves both the sanitizer test run and
  # the fuzz targets (.ci/run).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    -Wno-error=unused-const-variable) # clang-only warning in code gcc builds clean
  add_link_options(-fsanitize=address,undefined)
  set(GNSSRAY_FUZZ_COVERAGE -fsanitize=fuzzer-no-link)
endif()
if(GNSSRAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors on our own code only (third-party headers are SYSTEM includes).
set(GNSSRAY_WARNINGS -Wall -Wextra -Werror)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports -Wrestrict false positives inside libstdc++'s string operator+ at -O3
  # (GCC bug 105329); the warning says nothing about our code.
  list(APPEND GNSSRAY_WARNINGS -Wno-restrict)
endif()
if(GNSSRAY_BUILD_FUZZ)
  # The fuzz build (clang, scripts/fuzz.sh) reports warnings without failing on them: clang
  # warns where GCC does not, and the GCC Release and sanitizer builds enforce -Werror.
  list(APPEND GNSSRAY_WARNINGS -Wno-error)
endif()

add_subdirectory(src)
include(python) # the Python module gnssray._gnssray (GNSSRAY_PYTHON, docs/python.md)

if(GNSSRAY_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(GNSSRAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GNSSRAY_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The fuzz targets (tests/fuzz): replayed by the tests in every build; with GNSSRAY_BUILD_FUZZ
# and clang also built as libFuzzer binaries (scripts/fuzz.sh).
if(GNSSRAY_BUILD_TESTS OR GNSSRAY_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(gnssray_install)
