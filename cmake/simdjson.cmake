include_guard(GLOBAL)
# simdjson: the CityJSON reader's parser (module mesh; measured against nlohmann-json in
# bench/bench_json.cpp, docs/json.md).
find_package(simdjson REQUIRED)
if(NOT TARGET Dep::simdjson)
  add_library(Dep::simdjson INTERFACE IMPORTED)
  target_link_libraries(Dep::simdjson INTERFACE simdjson::simdjson)
endif()
