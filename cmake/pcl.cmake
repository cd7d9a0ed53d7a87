include_guard(GLOBAL)
# PCL's config drags in VTK; only the io component is used (PCD and PLY readers).
find_package(PCL 1.12 REQUIRED COMPONENTS common io)
if(NOT TARGET Dep::pcl)
  add_library(Dep::pcl INTERFACE IMPORTED)
  target_include_directories(Dep::pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(Dep::pcl INTERFACE ${PCL_DEFINITIONS})
  target_link_libraries(Dep::pcl INTERFACE ${PCL_LIBRARIES})
endif()
