# libFuzzer target for the LAS header/VLR parser (clang only). tests/fuzz/CMakeLists.txt
# includes this file when GNSSRAY_BUILD_FUZZ is ON. The parser's sources are compiled into the
# target itself so that they carry the fuzzer's coverage instrumentation.
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DGNSSRAY_BUILD_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_las
#   mkdir -p /tmp/las-corpus && build-fuzz/tests/fuzz/fuzz_las -max_total_time=60 /tmp/las-corpus \
#     tests/fuzz/corpus_las ../shared/data/lidar
add_executable(fuzz_las ${CMAKE_CURRENT_LIST_DIR}/fuzz_las.cpp ${PROJECT_SOURCE_DIR}/src/lidar/las_format.cpp
  ${PROJECT_SOURCE_DIR}/src/core/error.cpp)
target_include_directories(fuzz_las PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fuzz_las PRIVATE Dep::eigen)
target_compile_options(fuzz_las PRIVATE ${GNSSRAY_WARNINGS} -g -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_las PRIVATE -fsanitize=fuzzer,address,undefined)
