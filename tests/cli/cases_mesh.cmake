# gnssray mesh-info, and --mesh in rays / skyplot: exit codes and key output.
set(MESH_DIR ${GNSSRAY_SHARED}/mesh)
gnssray_cli_test(mesh_info_no_args 2 "expected one model file" mesh-info)
gnssray_cli_test(mesh_info_missing 1 "cannot open" mesh-info ${CMAKE_CURRENT_BINARY_DIR}/no_such.json)
gnssray_cli_test(mesh_info_not_a_model 1 "neither CityJSON" mesh-info ${PROJECT_SOURCE_DIR}/CMakeLists.txt)
gnssray_cli_test(mesh_info_bad_lod 2 "--lod: expected best or a level of detail" mesh-info ${PROJECT_SOURCE_DIR}/CMakeLists.txt --lod top)
gnssray_cli_test(rays_reflections_need_mesh 2 "--reflections and --integrity need --mesh" rays --orbits nominal
  --at 2024-01-01T00:00:00Z --lla 52,4.4,0 --reflections)
if(EXISTS ${MESH_DIR}/DH_01_subs.city.json)
  gnssray_cli_test(mesh_info_no_crs 1 "has no CRS.*--crs" mesh-info ${MESH_DIR}/DH_01_subs.city.json)
  gnssray_cli_test(mesh_info_dutch 0 "objects: 9\n.*lods in file: 2\n.*extent \\(WGS84\\): lat 52\\.1"
    mesh-info ${MESH_DIR}/DH_01_subs.city.json --crs EPSG:28992)
  gnssray_cli_test(mesh_info_zurich 0 "format: CityJSON 1.1\ncrs: EPSG:2056\n.*objects: 161\n"
    mesh-info ${MESH_DIR}/zurich_subset_lod2.json)
  gnssray_cli_test(mesh_info_multi_lod 0 "lods in file: 1.2, 1.3, 2.2\nlods loaded: 1.2\n"
    mesh-info ${MESH_DIR}/multi_lod.json --crs EPSG:28992 --lod 1.2)
  # Receiver in the middle of the Zurich subset at street level; nominal orbits.
  gnssray_cli_test(rays_mesh_zurich 0 "blocked_by,path,extra_path_m,facet,reflect_e_m,reflect_n_m,reflect_u_m\n"
    rays --mesh ${MESH_DIR}/zurich_subset_lod2.json --orbits nominal --at 2024-03-01T12:00:00Z
    --lla 47.3770,8.5400,460 --reflections --format csv)
  gnssray_cli_test(rays_mesh_json 0 "\"blocked_by\": \"mesh\",\n +\"path\": \"NLOS\".*\"usable_hdop\": [0-9.]+" rays
    --mesh ${MESH_DIR}/zurich_subset_lod2.json --orbits nominal --at 2024-03-01T12:00:00Z --lla 47.3814171,8.5339540,454
    --integrity --format json)
endif()
if(EXISTS ${MESH_DIR}/zurich_subset_lod2.json)
  # Beside the west wall of a 20 m building part: the east is blocked by the mesh.
  gnssray_cli_test(rays_mesh_zurich_wall 0 "mesh +NLOS.*usable satellites [0-9]+, HDOP [0-9.]+"
    rays --mesh ${MESH_DIR}/zurich_subset_lod2.json --orbits nominal --at 2024-03-01T12:00:00Z
    --lla 47.3814171,8.5339540,454 --integrity)
  gnssray_cli_test(skyplot_mesh_only 0 "wrote .*sky_mesh.png: [0-9]+ satellites above the mask"
    skyplot --mesh ${MESH_DIR}/zurich_subset_lod2.json --orbits nominal --at 2024-03-01T12:00:00Z
    --lla 47.3814171,8.5339540,454 -o ${CMAKE_CURRENT_BINARY_DIR}/sky_mesh.png --size 300)
endif()

# gnssray availability: usage errors, then a small real run whose GeoTIFF must equal its CSV.
gnssray_cli_test(availability_no_bbox 2 "missing required option --bbox" availability --mesh m.json --orbits nominal
  --start 2024-03-01T00:00:00Z -o x)
gnssray_cli_test(availability_bad_grid 2 "--grid: expected ROWSxCOLS" availability --mesh m.json --orbits nominal
  --start 2024-03-01T00:00:00Z --bbox 47,8,47.1,8.1 --grid 10by10 -o x)
gnssray_cli_test(availability_bad_compare 2 "--compare: expected two system sets" availability --mesh m.json
  --orbits nominal --start 2024-03-01T00:00:00Z --bbox 47,8,47.1,8.1 --compare GREC -o x)
find_program(GDALINFO gdalinfo)
find_program(GDAL_TRANSLATE gdal_translate)
find_package(Python3 COMPONENTS Interpreter)
if(EXISTS ${MESH_DIR}/zurich_subset_lod2.json AND GDALINFO AND GDAL_TRANSLATE AND Python3_Interpreter_FOUND)
  set(avail_prefix ${CMAKE_CURRENT_BINARY_DIR}/avail_zurich)
  gnssray_cli_test(availability_zurich 0 "wrote .*avail_zurich.tif, .csv, .png: 10 x 12 points, 30 epochs, bands G G_integrity GREC GREC_integrity GREC_minus_G GREC_minus_G_integrity"
    availability --mesh ${MESH_DIR}/zurich_subset_lod2.json --orbits nominal --start 2024-03-01T00:00:00Z
    --bbox 47.3809,8.5333,47.3819,8.5348 --grid 10x12 --duration 1h --compare G,GREC -o ${avail_prefix} --quiet)
  set_tests_properties(cli_availability_zurich PROPERTIES FIXTURES_SETUP availability_zurich)
  add_test(NAME cli_availability_geotiff_equals_csv
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_availability.py ${avail_prefix})
  set_tests_properties(cli_availability_geotiff_equals_csv PROPERTIES FIXTURES_REQUIRED availability_zurich
    LABELS "cli" PASS_REGULAR_EXPRESSION "GeoTIFF equals CSV: 6 bands, 720 values")
endif()

# Outputs are checked before any work: an -o into a folder that does not exist fails at once,
# with one line of ours (no GDAL line before it), whatever the command.
gnssray_cli_test(availability_output_folder_missing 1
  "^gnssray availability: [^\n]*/no_such_folder/av.tif: cannot write the output: the folder [^\n]*/no_such_folder does not exist\n$"
  availability --mesh ${CMAKE_CURRENT_BINARY_DIR}/absent.json --orbits nominal --start 2024-03-01T00:00:00Z
  --bbox 47.3809,8.5333,47.3819,8.5348 --grid 10x12 -o ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder/av)
gnssray_cli_test(voxelize_output_folder_missing 1 "^gnssray voxelize: [^\n]*cannot write the output: the folder [^\n]* does not exist\n$"
  voxelize absent.las -o ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder/m.gvx)
gnssray_cli_test(forecast_output_folder_under_a_file 1 "^gnssray forecast: [^\n]*cannot create the output folder"
  forecast --orbits nominal --plan absent.csv --altitudes 0 --start 2024-03-01T00:00:00Z --end 2024-03-01T01:00:00Z
  -o ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake/out)
gnssray_cli_test(unknown_option_named_once 2 "^gnssray observed: unknown option --bogus \\(see gnssray observed --help\\)\n$"
  observed --bogus)
