include_guard(GLOBAL)
# Dep::cairo: 2-D drawing for the sky plots (its SVG, PDF and PNG surfaces, text through
# fontconfig/FreeType), found with pkg-config (Debian: libcairo2-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GNSSRAY_CAIRO REQUIRED IMPORTED_TARGET cairo cairo-png cairo-svg cairo-pdf)
if(NOT TARGET Dep::cairo)
  add_library(Dep::cairo INTERFACE IMPORTED)
  target_link_libraries(Dep::cairo INTERFACE PkgConfig::GNSSRAY_CAIRO)
endif()
