include_guard(GLOBAL)
# nlohmann-json (header-only): gnssray's JSON reading and writing, used only inside src/.
find_package(nlohmann_json 3.10 REQUIRED)
if(NOT TARGET Dep::nlohmann_json)
  add_library(Dep::nlohmann_json INTERFACE IMPORTED)
  target_link_libraries(Dep::nlohmann_json INTERFACE nlohmann_json::nlohmann_json)
endif()
