# bench_json compares nlohmann-json, gnssray's parseJson() and simdjson on the CityJSON models.
include(${PROJECT_SOURCE_DIR}/cmake/simdjson.cmake)
target_link_libraries(bench_json PRIVATE Dep::nlohmann_json Dep::simdjson)
