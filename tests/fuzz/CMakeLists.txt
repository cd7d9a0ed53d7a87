# Fuzz targets for every reader and parser (docs/robustness.md). Each target is one source file
# defining LLVMFuzzerTestOneInput, declared here with gnssray_fuzz_target(), compiled once and
# linked into two executables:
#  - replay_<name> (every build with tests): a plain executable that feeds the files it is given
#    to the target, and the ctest fuzz_replay_<name> that replays the committed inputs
#    (regressions/<name>/ = crashes found, seeds/<name>/ = tiny synthetic seeds) under whatever
#    sanitizers the build has. An input must end in success or a gnssray::Error, never a crash.
#  - fuzz_<name> (GNSSRAY_BUILD_FUZZ=ON with clang; scripts/fuzz.sh): the libFuzzer binary, with
#    the whole library instrumented (top-level CMakeLists.txt). Its seed corpus is copied at
#    configure time from the shared real files into <build>/fuzz/corpus/<name>/ (never into the
#    repository); scripts/fuzz.sh reads <build>/fuzz/targets.txt to know what to run.
#
# Adding a reader (RINEX, NMEA, CityJSON, OBJ, ...) is: write fuzz_<name>.cpp (fuzz_support.hpp
# has the helpers), then one line here, e.g.
#   gnssray_fuzz_target(rinex SOURCE fuzz_rinex.cpp SEEDS obs/*.rnx obs/*.??o DICT dict/rinex.dict)
# SEEDS are globs relative to ../shared/data (or absolute paths); MAX_LEN caps the input length in bytes (default
# 65536); DEFINES are compile definitions for the source (one source can serve several targets).
get_filename_component(GNSSRAY_FUZZ_SHARED ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
set(GNSSRAY_FUZZ_LIST ${CMAKE_BINARY_DIR}/fuzz/targets.txt)
file(WRITE ${GNSSRAY_FUZZ_LIST} "# name|binary|corpus|dictionary|max_len (written by tests/fuzz/CMakeLists.txt)\n")
set(GNSSRAY_FUZZ_LIBFUZZER OFF)
if(GNSSRAY_BUILD_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(GNSSRAY_FUZZ_LIBFUZZER ON)
elseif(GNSSRAY_BUILD_FUZZ)
  message(WARNING "GNSSRAY_BUILD_FUZZ needs clang (libFuzzer); only the replay executables are built")
endif()

# Each source is compiled once, into an OBJECT library that both executables of a target link
# (their compile flags are the same), and the replayer's main once for every replay_<name>: in
# the instrumented build every compile counts.
if(GNSSRAY_BUILD_TESTS)
  add_library(gnssray_fuzz_replay_main OBJECT replay_main.cpp)
  target_compile_options(gnssray_fuzz_replay_main PRIVATE ${GNSSRAY_WARNINGS})
endif()

function(gnssray_fuzz_target name)
  cmake_parse_arguments(F "" "SOURCE;DICT;MAX_LEN" "SEEDS;DEFINES" ${ARGN})
  if(NOT F_MAX_LEN)
    set(F_MAX_LEN 65536)
  endif()
  set(objects fuzz_objects_${name})
  add_library(${objects} OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/${F_SOURCE})
  target_compile_definitions(${objects} PRIVATE ${F_DEFINES})
  target_compile_options(${objects} PRIVATE ${GNSSRAY_WARNINGS} ${GNSSRAY_FUZZ_COVERAGE})
  target_include_directories(${objects} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${objects} PRIVATE gnssray::gnssray)
  set(targets)
  if(GNSSRAY_BUILD_TESTS)
    add_executable(replay_${name} $<TARGET_OBJECTS:${objects}> $<TARGET_OBJECTS:gnssray_fuzz_replay_main>)
    list(APPEND targets replay_${name})
    set(inputs)
    foreach(dir IN ITEMS regressions seeds)
      if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name})
        list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name})
      endif()
    endforeach()
    if(inputs)
      add_test(NAME fuzz_replay_${name} COMMAND replay_${name} ${inputs})
      set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS "fuzz" TIMEOUT 120)
    endif()
  endif()
  if(GNSSRAY_FUZZ_LIBFUZZER)
    add_executable(fuzz_${name} $<TARGET_OBJECTS:${objects}>)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND targets fuzz_${name})
    set(corpus ${CMAKE_BINARY_DIR}/fuzz/corpus/${name})
    file(MAKE_DIRECTORY ${corpus})
    set(globs)
    foreach(g IN LISTS F_SEEDS)
      if(IS_ABSOLUTE ${g})
        list(APPEND globs ${g})
      else()
        list(APPEND globs ${GNSSRAY_FUZZ_SHARED}/${g})
      endif()
    endforeach()
    list(APPEND globs ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}/* ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
    file(GLOB seeds LIST_DIRECTORIES false ${globs})
    foreach(f IN LISTS seeds)
      get_filename_component(base ${f} NAME)
      file(COPY_FILE ${f} ${corpus}/${base} ONLY_IF_DIFFERENT)
    endforeach()
    set(dict "")
    if(F_DICT)
      set(dict ${CMAKE_CURRENT_SOURCE_DIR}/${F_DICT})
    endif()
    file(APPEND ${GNSSRAY_FUZZ_LIST} "${name}|${CMAKE_CURRENT_BINARY_DIR}/fuzz_${name}|${corpus}|${dict}|${F_MAX_LEN}\n")
  endif()
  foreach(t IN LISTS targets)
    set_target_properties(${t} PROPERTIES LINKER_LANGUAGE CXX)
    target_link_libraries(${t} PRIVATE gnssray::gnssray)
  endforeach()
endfunction()

# Orbits and time.
gnssray_fuzz_target(sp3 SOURCE fuzz_sp3.cpp SEEDS orbits/*.sp3 orbits/*.SP3 orbits/edge_cases/* DICT dict/sp3.dict
  MAX_LEN 24000)
gnssray_fuzz_target(time SOURCE fuzz_time.cpp DICT dict/time.dict MAX_LEN 256)
# The orbit sources of issue 23 (one target per reader, one source file), and the registry's dispatch.
gnssray_fuzz_target(nav_rinex SOURCE fuzz_orbit_sources.cpp DEFINES GNSSRAY_FUZZ_MODE=1 SEEDS nav/*
  DICT dict/orbit_sources.dict MAX_LEN 24000)
gnssray_fuzz_target(almanac_yuma SOURCE fuzz_orbit_sources.cpp DEFINES GNSSRAY_FUZZ_MODE=2
  DICT dict/orbit_sources.dict MAX_LEN 16000)
gnssray_fuzz_target(almanac_sem SOURCE fuzz_orbit_sources.cpp DEFINES GNSSRAY_FUZZ_MODE=3
  DICT dict/orbit_sources.dict MAX_LEN 8000)
gnssray_fuzz_target(almanac_galileo SOURCE fuzz_orbit_sources.cpp DEFINES GNSSRAY_FUZZ_MODE=4
  DICT dict/orbit_sources.dict MAX_LEN 8000)
gnssray_fuzz_target(tle SOURCE fuzz_orbit_sources.cpp DEFINES GNSSRAY_FUZZ_MODE=5 DICT dict/orbit_sources.dict
  MAX_LEN 4000)
gnssray_fuzz_target(orbit_file SOURCE fuzz_orbit_sources.cpp DEFINES GNSSRAY_FUZZ_MODE=6
  DICT dict/orbit_sources.dict MAX_LEN 24000)
# Point clouds: the LAS header parser in memory, then each format through openPointCloud.
gnssray_fuzz_target(las SOURCE fuzz_las.cpp SEEDS lidar/*.las MAX_LEN 65536)
gnssray_fuzz_target(cloud_las SOURCE fuzz_cloud.cpp DEFINES GNSSRAY_FUZZ_EXT=".las" SEEDS lidar/*.las)
gnssray_fuzz_target(cloud_laz SOURCE fuzz_cloud.cpp DEFINES GNSSRAY_FUZZ_EXT=".laz" SEEDS lidar/*.laz)
gnssray_fuzz_target(cloud_pcd SOURCE fuzz_cloud.cpp DEFINES GNSSRAY_FUZZ_EXT=".pcd" DICT dict/pcd.dict)
gnssray_fuzz_target(cloud_ply SOURCE fuzz_cloud.cpp DEFINES GNSSRAY_FUZZ_EXT=".ply" DICT dict/ply.dict)
gnssray_fuzz_target(cloud_xyz SOURCE fuzz_cloud.cpp DEFINES GNSSRAY_FUZZ_EXT=".xyz")
# Maps and the voxelize/forecast options.
gnssray_fuzz_target(gvx SOURCE fuzz_gvx.cpp SEEDS ${PROJECT_SOURCE_DIR}/tests/data/map_v1/*.gvx DICT dict/gvx.dict MAX_LEN 65536)
gnssray_fuzz_target(class_map SOURCE fuzz_class_map.cpp DICT dict/class_map.dict MAX_LEN 512)
gnssray_fuzz_target(signal_model SOURCE fuzz_signal_model.cpp DICT dict/signal_model.dict MAX_LEN 512)
# Forecast plans.
gnssray_fuzz_target(plan_csv SOURCE fuzz_plan.cpp DEFINES GNSSRAY_FUZZ_EXT=".csv" SEEDS ${PROJECT_SOURCE_DIR}/data/*.csv)
gnssray_fuzz_target(plan_geojson SOURCE fuzz_plan.cpp DEFINES GNSSRAY_FUZZ_EXT=".geojson" DICT dict/geojson.dict)
gnssray_fuzz_target(plan_kml SOURCE fuzz_plan.cpp DEFINES GNSSRAY_FUZZ_EXT=".kml" DICT dict/kml.dict)

# Receiver observations: RINEX (and Hatanaka) text, NMEA text, and files through the
# decompressors (gzip, Unix compress) and the content dispatch.
gnssray_fuzz_target(obs_rinex SOURCE fuzz_obs.cpp DEFINES GNSSRAY_FUZZ_MODE=1 SEEDS obs/*.rnx obs/*.??o DICT dict/rinex.dict)
gnssray_fuzz_target(obs_nmea SOURCE fuzz_obs.cpp DEFINES GNSSRAY_FUZZ_MODE=2 SEEDS nmea/* DICT dict/nmea.dict)
gnssray_fuzz_target(obs_file SOURCE fuzz_obs.cpp DEFINES GNSSRAY_FUZZ_MODE=3 SEEDS obs/orekit_2016-02-13/*.Z obs/*.rnx nmea/pixel6.nmea DICT dict/rinex.dict)
gnssray_fuzz_target(obs_gnsslogger SOURCE fuzz_obs.cpp DEFINES GNSSRAY_FUZZ_MODE=4)
gnssray_fuzz_target(track SOURCE fuzz_obs.cpp DEFINES GNSSRAY_FUZZ_MODE=5 SEEDS urban/ramat-gan/original_route.kml)
# City models.
gnssray_fuzz_target(mesh_cityjson SOURCE fuzz_mesh.cpp DEFINES GNSSRAY_FUZZ_EXT=".json" SEEDS mesh/*.json DICT dict/cityjson.dict)
gnssray_fuzz_target(mesh_obj SOURCE fuzz_mesh.cpp DEFINES GNSSRAY_FUZZ_EXT=".obj" DICT dict/obj.dict)
gnssray_fuzz_target(footprint_kml SOURCE fuzz_footprints.cpp SEEDS urban/ramat-gan/building3d.kml DICT dict/kml.dict)

# Hostile files through the gnssray command: huge header claims refused fast and small, and no
# raw bytes from a file in its output (hostile_files.py says what and why).
find_package(Python3 COMPONENTS Interpreter)
if(GNSSRAY_BUILD_TESTS AND TARGET gnssray_cli AND Python3_FOUND)
  add_test(NAME fuzz_hostile_files COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hostile_files.py
    $<TARGET_FILE:gnssray_cli> ${CMAKE_CURRENT_BINARY_DIR}/hostile ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${GNSSRAY_FUZZ_SHARED}
    $<IF:$<BOOL:${GNSSRAY_SANITIZE}>,sanitized,plain>)
  set_tests_properties(fuzz_hostile_files PROPERTIES LABELS "fuzz" TIMEOUT 120)
endif()
