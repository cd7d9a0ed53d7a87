# gnssray info / export / voxelize: exit codes (1 bad input, 2 bad usage) and key output.
gnssray_cli_test(info_no_args 2 "expected one map file" info)
gnssray_cli_test(info_bad_format 2 "--format: expected text or json" info x.gvx --format xml)
gnssray_cli_test(info_missing_file 1 "cannot open" info ${CMAKE_CURRENT_BINARY_DIR}/no_such_map.gvx)
gnssray_cli_test(info_not_a_map 1 "not a gnssray map" info ${PROJECT_SOURCE_DIR}/CMakeLists.txt)
gnssray_cli_test(info_directory 1 "is a directory" info ${CMAKE_CURRENT_SOURCE_DIR})
gnssray_cli_test(export_bad_layer 2 "--layer: the map has no layer 'roof' \\(its layers: building, foliage\\)"
  export ${PROJECT_SOURCE_DIR}/tests/data/map_v1/v1_mixed.gvx --layer roof --csv ${CMAKE_CURRENT_BINARY_DIR}/never.csv)
gnssray_cli_test(export_no_layer 2 "missing required option --layer" export x.gvx --csv o.csv)
gnssray_cli_test(export_two_outputs 2 "exactly one of --octomap" export x.gvx --layer building --csv a.csv --octomap a.bt)
gnssray_cli_test(export_not_a_map 1 "not a gnssray map" export ${PROJECT_SOURCE_DIR}/CMakeLists.txt --layer building --csv ${CMAKE_CURRENT_BINARY_DIR}/never.csv)
gnssray_cli_test(info_unknown_short_option 2 "unknown option -x" info m.gvx -x)
gnssray_cli_test(info_help_shows_usage 0 "usage: gnssray info MAP.gvx" info --help)

# voxelize: usage errors come before any input is opened.
gnssray_cli_test(voxelize_no_output 2 "missing required option --output" voxelize in.las)
gnssray_cli_test(voxelize_no_input 2 "no input point clouds" voxelize -o ${CMAKE_CURRENT_BINARY_DIR}/never.gvx)
gnssray_cli_test(voxelize_bad_class_map 2 "class map: unknown target 'roof'" voxelize in.las -o x.gvx --class-map "roof=6")
gnssray_cli_test(voxelize_bad_voxel 2 "--voxel: expected a number from 0.05 to 10 m, got .20." voxelize in.las -o x.gvx --voxel 20)
gnssray_cli_test(voxelize_bad_heights 2 "--heights: expected" voxelize in.las -o x.gvx --heights geoid)
gnssray_cli_test(voxelize_bad_max_memory 2 "--max-memory: expected a size" voxelize in.las -o x.gvx --max-memory lots)
gnssray_cli_test(voxelize_missing_input 1 "cannot open" voxelize ${CMAKE_CURRENT_BINARY_DIR}/no_such.las -o ${CMAKE_CURRENT_BINARY_DIR}/never.gvx)

# On real files when the shared data is present: a small map as the fixture of info and export.
if(EXISTS ${GNSSRAY_SHARED}/lidar/warsaw_small.las)
  set(cli_map ${CMAKE_CURRENT_BINARY_DIR}/cli_warsaw.gvx)
  gnssray_cli_test(voxelize_warsaw 0 "voxels: +building 0, foliage 1176 \\(0.500 m\\)"
    voxelize ${GNSSRAY_SHARED}/lidar/warsaw_small.las --crs EPSG:2180 -o ${cli_map} --quiet)
  set_tests_properties(cli_voxelize_warsaw PROPERTIES FIXTURES_SETUP voxel_cli_map)
  gnssray_cli_test(voxelize_two_file_mode 0 "kept: +building 1619, foliage 1619, ground 2762, ignored 0"
    voxelize --buildings ${GNSSRAY_SHARED}/lidar/warsaw_small.las --foliage ${GNSSRAY_SHARED}/lidar/warsaw_small.las
    --crs EPSG:2180 -o ${CMAKE_CURRENT_BINARY_DIR}/cli_two_file.gvx --quiet)
  gnssray_cli_test(voxelize_no_crs_in_file 1 "has no CRS.*--crs"
    voxelize ${GNSSRAY_SHARED}/lidar/sample_c.las -o ${CMAKE_CURRENT_BINARY_DIR}/never.gvx)
  gnssray_cli_test(voxelize_refused_memory 1 "voxelizing needs up to .* MiB .* but only 1.0 MiB are available"
    voxelize ${GNSSRAY_SHARED}/lidar/warsaw_small.las --crs EPSG:2180 -o ${CMAKE_CURRENT_BINARY_DIR}/never.gvx --max-memory 1M)
  gnssray_cli_test(info_text 0 "voxel size: 0.500 m.*layer foliage: 1176 voxels" info ${cli_map})
  gnssray_cli_test(info_json 0 "\"voxel_size_m\": 0.5.*\"foliage\": \\{[^}]*\"voxels\": 1176" info ${cli_map} --format json)
  gnssray_cli_test(export_csv 0 "wrote 1176 foliage voxels" export ${cli_map} --layer foliage --csv ${CMAKE_CURRENT_BINARY_DIR}/cli_foliage.csv)
  gnssray_cli_test(export_octomap 0 "wrote 1176 foliage voxels .*octree frame: axes parallel to ECEF"
    export ${cli_map} --layer foliage --octomap ${CMAKE_CURRENT_BINARY_DIR}/cli_foliage.bt)
  gnssray_cli_test(export_bad_extension 2 "must end in .bt" export ${cli_map} --layer foliage --octomap ${CMAKE_CURRENT_BINARY_DIR}/x.vtk)
  set_tests_properties(cli_info_text cli_info_json cli_export_csv cli_export_octomap cli_export_bad_extension
    PROPERTIES FIXTURES_REQUIRED voxel_cli_map)
endif()
