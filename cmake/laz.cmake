# Included by gnssray_dependencies.cmake; does nothing unless GNSSRAY_WITH_LAZ is ON.
if(NOT GNSSRAY_WITH_LAZ)
  return()
endif()
include_guard(GLOBAL)
# Dep::laz: the LAZ decoder, a static library built by cargo from src/lidar/laz_capi (a C ABI over
# the Rust crate `laz`, the maintained port of LASzip). In gnssray's own build, cargo runs at
# build time into the build tree (crate sources cached in CARGO_HOME, ~/.cargo by default; set
# GNSSRAY_CARGO_OFFLINE=ON to forbid network access once they are fetched). An installed package
# finds the copy installed beside libgnssray.a.
find_package(Threads REQUIRED)
set(_gnssray_laz_crate ${CMAKE_CURRENT_LIST_DIR}/../src/lidar/laz_capi)
set(_gnssray_laz_name ${CMAKE_STATIC_LIBRARY_PREFIX}gnssray_laz_capi${CMAKE_STATIC_LIBRARY_SUFFIX})

if(EXISTS ${_gnssray_laz_crate}/Cargo.toml)
  find_program(GNSSRAY_CARGO cargo HINTS $ENV{CARGO_HOME}/bin $ENV{HOME}/.cargo/bin)
  if(NOT GNSSRAY_CARGO)
    message(FATAL_ERROR "GNSSRAY_WITH_LAZ is ON but cargo was not found: install a Rust toolchain >= 1.68 "
      "(scripts/setup.sh does), set GNSSRAY_CARGO to its cargo, or configure with -DGNSSRAY_WITH_LAZ=OFF")
  endif()
  option(GNSSRAY_CARGO_OFFLINE "Build the LAZ decoder with cargo --offline (crates already in CARGO_HOME)" OFF)
  set(_gnssray_laz_target_dir ${CMAKE_BINARY_DIR}/laz_capi)
  set(_gnssray_laz_lib ${_gnssray_laz_target_dir}/release/${_gnssray_laz_name})
  set(_gnssray_cargo_args build --release --locked --quiet --manifest-path ${_gnssray_laz_crate}/Cargo.toml)
  if(GNSSRAY_CARGO_OFFLINE)
    list(APPEND _gnssray_cargo_args --offline)
  endif()
  # Always run: cargo's own dependency tracking makes an up-to-date build a no-op.
  add_custom_target(gnssray_laz_capi
    COMMAND ${CMAKE_COMMAND} -E env CARGO_TARGET_DIR=${_gnssray_laz_target_dir} ${GNSSRAY_CARGO} ${_gnssray_cargo_args}
    BYPRODUCTS ${_gnssray_laz_lib}
    WORKING_DIRECTORY ${_gnssray_laz_crate}
    COMMENT "cargo: building the LAZ decoder (crate laz)"
    VERBATIM)
  add_library(Dep::laz STATIC IMPORTED GLOBAL)
  set_target_properties(Dep::laz PROPERTIES IMPORTED_LOCATION ${_gnssray_laz_lib})
  add_dependencies(Dep::laz gnssray_laz_capi)
  install(FILES ${_gnssray_laz_lib} DESTINATION ${CMAKE_INSTALL_LIBDIR})
else()
  # Installed package: lib/cmake/gnssray/laz.cmake -> lib/libgnssray_laz_capi.a
  get_filename_component(_gnssray_laz_lib ${CMAKE_CURRENT_LIST_DIR}/../../${_gnssray_laz_name} ABSOLUTE)
  if(NOT EXISTS ${_gnssray_laz_lib})
    message(FATAL_ERROR "gnssray was built with LAZ support but ${_gnssray_laz_lib} is missing")
  endif()
  add_library(Dep::laz STATIC IMPORTED)
  set_target_properties(Dep::laz PROPERTIES IMPORTED_LOCATION ${_gnssray_laz_lib})
endif()
# What a Rust static library needs from the system (rustc --print native-static-libs), and the
# switch that compiles gnssray's LAZ path.
set_property(TARGET Dep::laz PROPERTY INTERFACE_LINK_LIBRARIES Threads::Threads ${CMAKE_DL_LIBS} m)
set_property(TARGET Dep::laz PROPERTY INTERFACE_COMPILE_DEFINITIONS GNSSRAY_WITH_LAZ)
