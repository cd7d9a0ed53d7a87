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
  gnssray_cli_test(rays_mesh_json_refused 2 "--format json does not carry the mesh columns" rays
    --mesh ${MESH_DIR}/zurich_subset_lod2.json --orbits nominal --at 2024-03-01T12:00:00Z --lla 47.377,8.54,460
    --format json)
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
