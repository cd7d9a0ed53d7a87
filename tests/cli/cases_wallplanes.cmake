# --wall-planes: reflections off planes fitted to a map's building voxels (docs/mesh.md), on the
# synthetic street canyon (facades at x = -10 m and +10 m about enu:37.0861,-76.3799,0), and the
# option checks (exit 2).
set(wp_dir ${CMAKE_CURRENT_BINARY_DIR}/wallplanes)
file(MAKE_DIRECTORY ${wp_dir})
gnssray_cli_test(wallplanes_synth_canyon 0 "wrote .*canyon.las"
  synth canyon --length 60 --no-ground -o ${wp_dir}/canyon.las) # 60 m: the receivers are in its middle
set_tests_properties(cli_wallplanes_synth_canyon PROPERTIES FIXTURES_SETUP wp_canyon_las)
gnssray_cli_test(wallplanes_voxelize_canyon 0 "wrote:.*canyon.gvx" voxelize ${wp_dir}/canyon.las
  -o ${wp_dir}/canyon.gvx --quiet)
set_tests_properties(cli_wallplanes_voxelize_canyon PROPERTIES FIXTURES_REQUIRED wp_canyon_las
  FIXTURES_SETUP wp_canyon_gvx)
# Receiver 3 m east of the street's middle line, 1.5 m up: the east facade (36 m high, 7 m away)
# reflects the western sky, so some satellite is LOS+multipath or NLOS-reflected off a voxel plane.
gnssray_cli_test(wallplanes_rays_csv 0 "blocked_by,path,extra_path_m,facet.*(LOS\\+multipath|NLOS-reflected),[0-9.]+,plane:[0-9]+,"
  rays --map ${wp_dir}/canyon.gvx --orbits nominal --at 2024-03-01T12:00:00Z --lla 37.0861,-76.3798662,1.5
  --wall-planes --format csv)
gnssray_cli_test(wallplanes_rays_table 0 "reflections off [0-9]+ wall planes fitted to [0-9]+ building voxels.*plane:[0-9]+"
  rays --map ${wp_dir}/canyon.gvx --orbits nominal --at 2024-03-01T12:00:00Z --lla 37.0861,-76.3798662,1.5
  --wall-planes)
gnssray_cli_test(wallplanes_rays_json 0 "\"facet_source\": \"voxel plane\".*\"mesh\": null"
  rays --map ${wp_dir}/canyon.gvx --orbits nominal --at 2024-03-01T12:00:00Z --lla 37.0861,-76.3798662,1.5
  --integrity --wall-planes --format json)
gnssray_cli_test(wallplanes_forecast 0 "reflections off [1-9][0-9]* voxel wall planes \\(integrity: reflected satellites excluded\\).*wrote"
  forecast --map ${wp_dir}/canyon.gvx --orbits nominal --grid 37.0860,-76.3800,37.0862,-76.3798,10 --altitudes 1.5
  --ellipsoidal --start 2024-03-01T12:00:00Z --end 2024-03-01T12:10:00Z --step 10min --integrity --wall-planes
  -o ${wp_dir}/forecast)
set_tests_properties(cli_wallplanes_rays_csv cli_wallplanes_rays_table cli_wallplanes_rays_json
  cli_wallplanes_forecast PROPERTIES FIXTURES_REQUIRED wp_canyon_gvx)

gnssray_cli_test(wallplanes_need_map 2 "--wall-planes needs --map" rays --mesh m.obj --orbits nominal
  --at 2024-01-01T00:00:00Z --lla 52,4.4,0 --wall-planes)
gnssray_cli_test(wallplanes_options_need_flag 2 "--plane-tolerance, --plane-min-area and --wall-fill need --wall-planes"
  rays --map m.gvx --orbits nominal --at 2024-01-01T00:00:00Z --lla 52,4.4,0 --plane-min-area 5)
gnssray_cli_test(wallplanes_bad_tolerance 2 "--plane-tolerance" rays --map ${wp_dir}/canyon.gvx --orbits nominal
  --at 2024-01-01T00:00:00Z --lla 52,4.4,0 --wall-planes --plane-tolerance 9)
gnssray_cli_test(wallplanes_forecast_needs_integrity 2 "--wall-planes: forecast uses reflections with --integrity only"
  forecast --map ${wp_dir}/canyon.gvx --orbits nominal --grid 37,-76,37.001,-75.999,50 --start 2024-03-01T12:00:00Z
  --end 2024-03-01T12:10:00Z --wall-planes -o ${wp_dir}/never)
set_tests_properties(cli_wallplanes_bad_tolerance cli_wallplanes_forecast_needs_integrity PROPERTIES
  FIXTURES_REQUIRED wp_canyon_gvx)

# availability with --map --wall-planes beside the same blocks as an OBJ (ground from the mesh):
# the integrity band exists and the run names the planes' source.
file(WRITE ${wp_dir}/canyon.obj "g east\nv 10 -60 0\nv 25 -60 0\nv 10 60 0\nv 25 60 0\nv 10 -60 36\nv 25 -60 36\nv 10 60 36\nv 25 60 36\n"
  "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n"
  "g west\nv -25 -60 0\nv -10 -60 0\nv -25 60 0\nv -10 60 0\nv -25 -60 14\nv -10 -60 14\nv -25 60 14\nv -10 60 14\n"
  "f 9 11 12 10\nf 13 14 16 15\nf 9 10 14 13\nf 11 15 16 12\nf 9 13 15 11\nf 10 12 16 14\n")
gnssray_cli_test(wallplanes_availability 0 "wrote .*avail.tif, .csv, .png: 2 x 2 points, 5 epochs, bands GREC GREC_integrity"
  availability --mesh ${wp_dir}/canyon.obj --mesh-crs enu:37.0861,-76.3799,0 --map ${wp_dir}/canyon.gvx --wall-planes
  --orbits nominal --start 2024-03-01T12:00:00Z --duration 10min --step 2min --bbox 37.08605,-76.37995,37.08615,-76.37985
  --grid 2x2 -o ${wp_dir}/avail)
set_tests_properties(cli_wallplanes_availability PROPERTIES FIXTURES_REQUIRED wp_canyon_gvx)
gnssray_cli_test(wallplanes_availability_map_alone 2 "--map: availability reads a map only for --wall-planes"
  availability --mesh m.obj --map m.gvx --orbits nominal --start 2024-03-01T12:00:00Z --bbox 37,-76,37.001,-75.999 -o x)
