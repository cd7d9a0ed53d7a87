include_guard(GLOBAL)
# GDAL (Debian libgdal-dev): GeoTIFF output of availability maps (module availability).
find_package(GDAL REQUIRED)
if(NOT TARGET Dep::gdal)
  add_library(Dep::gdal INTERFACE IMPORTED)
  target_link_libraries(Dep::gdal INTERFACE GDAL::GDAL)
endif()
