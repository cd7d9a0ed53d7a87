include_guard(GLOBAL)
# Dep::png: libpng (Debian: libpng-dev), for the forecast's map picture, whose size makes the
# encoder's speed matter: libpng lets the caller choose the zlib level, cairo's PNG writer does not.
find_package(PNG REQUIRED)
if(NOT TARGET Dep::png)
  add_library(Dep::png INTERFACE IMPORTED)
  target_link_libraries(Dep::png INTERFACE PNG::PNG)
endif()
