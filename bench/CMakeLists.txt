# Benchmarks (Google Benchmark): measured with `cmake --build build --target bench` and recorded in
# docs/benchmarks.md. Never run as tests.
find_package(benchmark REQUIRED)
# Embree 3: the mesh module links it; bench_raycast also uses it directly as a peer.
gnssray_use_dependency(embree)
file(GLOB GNSSRAY_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS GNSSRAY_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${GNSSRAY_WARNINGS})
  target_link_libraries(${name} PRIVATE gnssray::gnssray benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE GNSSRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES EXCLUDE_FROM_ALL ON RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${name}.cmake OPTIONAL) # a benchmark's own extra sources and peers
  list(APPEND bench_targets ${name})
endforeach()
if(bench_targets)
  add_custom_target(bench DEPENDS ${bench_targets})
endif()
