include_guard(GLOBAL)
# Dep::nanoflann (header-only): k-nearest-neighbour search on kd-trees for the per-point geometry
# features (Debian: libnanoflann-dev). Used only inside src/features.
find_package(nanoflann REQUIRED)
if(NOT TARGET Dep::nanoflann)
  add_library(Dep::nanoflann INTERFACE IMPORTED)
  target_link_libraries(Dep::nanoflann INTERFACE nanoflann::nanoflann)
endif()
