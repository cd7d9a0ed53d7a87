include_guard(GLOBAL)
# OctoMap's config exports plain library paths, not targets: wrap them.
find_package(octomap REQUIRED)
if(NOT TARGET Dep::octomap)
  add_library(Dep::octomap INTERFACE IMPORTED)
  target_include_directories(Dep::octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(Dep::octomap INTERFACE ${OCTOMAP_LIBRARIES})
endif()
