# bench_raycast compares gnssray with OctoMap, the PCL octree and Embree 3; each peer is one
# source file so that their headers never meet.
target_sources(bench_raycast PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/peers/raycast_octomap.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/peers/raycast_pcl.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/peers/raycast_embree.cpp)
target_include_directories(bench_raycast PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_raycast PRIVATE Dep::octomap Dep::pcl Dep::embree Dep::tbb)
