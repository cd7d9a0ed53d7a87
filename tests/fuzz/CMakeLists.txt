# libFuzzer targets (GNSSRAY_BUILD_FUZZ=ON with clang). The parser sources are compiled again here
# with coverage instrumentation so that libFuzzer sees inside them; the seed corpus is made at
# build time from the shared real files, by path (nothing is copied into the repository).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "GNSSRAY_BUILD_FUZZ needs clang (libFuzzer); the fuzz targets are not built")
  return()
endif()

set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
file(GLOB fuzz_lib_sources CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/core/error.cpp ${PROJECT_SOURCE_DIR}/src/core/io.cpp ${PROJECT_SOURCE_DIR}/src/core/text.cpp
  ${PROJECT_SOURCE_DIR}/src/time/*.cpp ${PROJECT_SOURCE_DIR}/src/geodesy/*.cpp ${PROJECT_SOURCE_DIR}/src/orbits/*.cpp)
add_library(gnssray_fuzz_orbits STATIC ${fuzz_lib_sources})
target_include_directories(gnssray_fuzz_orbits PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(gnssray_fuzz_orbits PRIVATE ${fuzz_flags} ${GNSSRAY_WARNINGS})
target_link_libraries(gnssray_fuzz_orbits PUBLIC Dep::eigen PRIVATE Dep::geographiclib Dep::zlib)

add_executable(fuzz_sp3 fuzz_sp3.cpp)
target_compile_options(fuzz_sp3 PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -g ${GNSSRAY_WARNINGS})
target_link_options(fuzz_sp3 PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_sp3 PRIVATE gnssray_fuzz_orbits)

# Seed corpus: the plain SP3 files of ../shared/data/orbits and its edge cases, copied into the
# build tree when fuzz_sp3 is built. Run: fuzz_sp3 -max_len=24000 -max_total_time=60 <corpus>.
set(corpus_dir ${CMAKE_CURRENT_BINARY_DIR}/corpus_sp3)
get_filename_component(shared_orbits ${PROJECT_SOURCE_DIR}/../shared/data/orbits ABSOLUTE)
add_custom_target(fuzz_sp3_corpus
  COMMAND ${CMAKE_COMMAND} -DSRC=${shared_orbits} -DDST=${corpus_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cmake
  COMMENT "fuzz_sp3 seed corpus from ${shared_orbits}")
add_dependencies(fuzz_sp3 fuzz_sp3_corpus)

if(GNSSRAY_BUILD_TESTS)
  # Replays the seeds (no mutation): a quick regression check that every seed still passes.
  add_test(NAME fuzz_sp3_seeds COMMAND fuzz_sp3 -runs=0 ${corpus_dir})
  set_tests_properties(fuzz_sp3_seeds PROPERTIES LABELS "fuzz")
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/las.cmake)
