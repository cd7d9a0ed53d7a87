include_guard(GLOBAL)
# GDAL (Debian libgdal-dev): GeoTIFF output and EPSG coordinates (module raster, for the
# availability, visibility and forecast rasters). Used as a COMPILE dependency: its headers, and
# the soname of its library, which the writer loads with dlopen when it first writes a GeoTIFF.
# Linking it would make every gnssray process load GDAL's ~65 shared libraries at start-up
# (+24 MB resident memory for `gnssray help`, measured).
find_package(GDAL REQUIRED)
if(NOT TARGET Dep::gdal)
  get_target_property(gnssray_gdal_includes GDAL::GDAL INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(gnssray_gdal_location GDAL::GDAL IMPORTED_LOCATION)
  if(NOT gnssray_gdal_location)
    set(gnssray_gdal_location ${GDAL_LIBRARY})
  endif()
  file(REAL_PATH ${gnssray_gdal_location} gnssray_gdal_real)
  get_filename_component(gnssray_gdal_name ${gnssray_gdal_real} NAME)
  string(REGEX MATCH "^lib[^.]+\\.so\\.[0-9]+" gnssray_gdal_soname "${gnssray_gdal_name}")
  if(NOT gnssray_gdal_soname)
    set(gnssray_gdal_soname ${gnssray_gdal_name})
  endif()
  add_library(Dep::gdal INTERFACE IMPORTED)
  target_include_directories(Dep::gdal SYSTEM INTERFACE ${gnssray_gdal_includes})
  target_compile_definitions(Dep::gdal INTERFACE GNSSRAY_GDAL_SONAME="${gnssray_gdal_soname}")
endif()
