include_guard(GLOBAL)
# simdjson: the fast parser measured against nlohmann-json in bench/bench_json.cpp (the candidate
# for the CityJSON reader of hundreds of MB; see docs/json.md). Not linked into the library yet.
find_package(simdjson REQUIRED)
if(NOT TARGET Dep::simdjson)
  add_library(Dep::simdjson INTERFACE IMPORTED)
  target_link_libraries(Dep::simdjson INTERFACE simdjson::simdjson)
endif()
