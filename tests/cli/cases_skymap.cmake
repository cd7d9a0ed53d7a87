# The sky-map model (--model skymap) in rays, skyplot and forecast, and gnssray visibility-map,
# on the wall scene's map (cases_raycast.cmake makes it) and, with the shared data, under the
# Megaplot forest classified by voxelize --classify (cases_classify.cmake makes mega.gvx).
set(SKYMAP_DIR ${CMAKE_CURRENT_BINARY_DIR}/skymap)
file(MAKE_DIRECTORY ${SKYMAP_DIR})
set(skymap_at --orbits nominal --at 2026-01-01T00:00:00Z)

gnssray_cli_test(rays_skymap 0
  "model: skymap:sigma=12.5,alpha=4,beta=0.25,gamma=1e-10,m_occ=5,[^\n]*\n[0-9]+ satellites above the mask, [0-9]+ usable, v_hat [0-9]+\\.[0-9][0-9][0-9]"
  rays --map ${synth_dir}/wall.gvx ${skymap_at} --lla 37.0861,-76.3799,1.5 --model skymap)
gnssray_cli_test(rays_skymap_csv 0 "status,usable,p\n[A-Z][0-9][0-9],[^\n]*,[01],[01]\\.[0-9][0-9][0-9][0-9]\n"
  rays --map ${synth_dir}/wall.gvx ${skymap_at} --lla 37.0861,-76.3799,1.5 --model skymap:binary=1 --format csv)
gnssray_cli_test(skyplot_skymap 0 "wrote .*skymap.png: [0-9]+ satellites above the mask, [0-9]+ usable"
  skyplot --map ${synth_dir}/wall.gvx ${skymap_at} --lla 37.0861,-76.3799,1.5 --model skymap -o ${SKYMAP_DIR}/skymap.png)
gnssray_cli_test(forecast_skymap 0 "model: skymap:sigma=12.5[^\n]*frame=normal"
  forecast --map ${synth_dir}/wall.gvx --orbits nominal --grid 37.08605,-76.38,37.0862,-76.3798,5 --altitudes 1.5
  --start 2026-01-01T00:00:00Z --end 2026-01-01T00:30:00Z --step 10min --model skymap --quiet -o ${SKYMAP_DIR}/fc)
foreach(t rays_skymap rays_skymap_csv skyplot_skymap forecast_skymap)
  set_tests_properties(cli_${t} PROPERTIES FIXTURES_REQUIRED synth_wall_gvx)
endforeach()
gnssray_cli_test(rays_skymap_bad_frame 2 "signal model skymap: frame: expected normal or vertical, got 'up'"
  rays --map never.gvx ${skymap_at} --lla 37.0861,-76.3799,1.5 --model skymap:frame=up)
gnssray_cli_test(rays_skymap_unknown_key 2 "signal model skymap: unknown parameter 'colour' \\(expected one of: sigma, alpha"
  rays --map never.gvx ${skymap_at} --lla 37.0861,-76.3799,1.5 --model skymap:colour=red)
gnssray_cli_test(rays_skymap_bad_mocc 2 "m_occ: expected a whole number of voxels, got '2.5'"
  rays --map never.gvx ${skymap_at} --lla 37.0861,-76.3799,1.5 --model skymap:m_occ=2.5)

# gnssray visibility-map: usage errors, then the wall map at 1 m, checked with gdalinfo,
# gdaltransform and gdal_translate against its CSV (check_visibility_map.py).
gnssray_cli_test(visibility_map_no_time 2 "give either --at TIME or --start TIME --end TIME"
  visibility-map --map never.gvx --orbits nominal -o ${SKYMAP_DIR}/never)
gnssray_cli_test(visibility_map_both_times 2 "give either --at TIME or --start TIME --end TIME"
  visibility-map --map never.gvx ${skymap_at} --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z -o ${SKYMAP_DIR}/never)
gnssray_cli_test(visibility_map_bad_cell 2 "--cell" visibility-map --map never.gvx ${skymap_at} --cell 0 -o ${SKYMAP_DIR}/never)
gnssray_cli_test(visibility_map_missing_map 1 "never.gvx" visibility-map --map ${SKYMAP_DIR}/never.gvx ${skymap_at}
  -o ${SKYMAP_DIR}/never)
find_program(GDALINFO gdalinfo)
find_program(GDAL_TRANSLATE gdal_translate)
find_program(GDALTRANSFORM gdaltransform)
find_package(Python3 COMPONENTS Interpreter)
gnssray_cli_test(visibility_map_wall 0
  "wrote .*vis_wall.tif, .csv, .png: 23 x 28 cells of 1.00 m \\(EPSG:32618\\), 566 on the terrain, 1 epoch, model skymap:"
  visibility-map --map ${synth_dir}/wall.gvx ${skymap_at} --cell 1 -o ${SKYMAP_DIR}/vis_wall --quiet)
set_tests_properties(cli_visibility_map_wall PROPERTIES FIXTURES_REQUIRED synth_wall_gvx FIXTURES_SETUP vis_wall)
gnssray_cli_test(visibility_map_window 0 "wrote .*vis_window.tif, .csv, .png: 12 x 14 cells of 2.00 m \\(EPSG:32618\\), [0-9]+ on the terrain, 4 epochs, model voxel-sum"
  visibility-map --map ${synth_dir}/wall.gvx --orbits nominal --start 2026-01-01T00:00:00Z --end 2026-01-01T00:30:00Z
  --model voxel-sum --cell 2 -o ${SKYMAP_DIR}/vis_window)
set_tests_properties(cli_visibility_map_window PROPERTIES FIXTURES_REQUIRED synth_wall_gvx)
gnssray_cli_test(visibility_map_missing_mesh 1 "never.obj" visibility-map --map ${synth_dir}/wall.gvx ${skymap_at}
  --mesh ${SKYMAP_DIR}/never.obj -o ${SKYMAP_DIR}/never)
set_tests_properties(cli_visibility_map_missing_mesh PROPERTIES FIXTURES_REQUIRED synth_wall_gvx)
if(GDALINFO AND GDAL_TRANSLATE AND GDALTRANSFORM AND Python3_Interpreter_FOUND)
  add_test(NAME cli_visibility_map_geotiff_equals_csv
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_visibility_map.py ${SKYMAP_DIR}/vis_wall 32618 23 28)
  set_tests_properties(cli_visibility_map_geotiff_equals_csv PROPERTIES FIXTURES_REQUIRED vis_wall LABELS "cli"
    PASS_REGULAR_EXPRESSION "GeoTIFF equals CSV: 3 bands, 1698 values, 234 nodata")
endif()

# Under the Megaplot canopy (class 1 in the survey, foliage after voxelize --classify): the sky
# is no longer open, by the per-ray model and by the sky-map model.
if(EXISTS ${GNSSRAY_SHARED}/lidar/Megaplot.laz AND GNSSRAY_WITH_LAZ)
  gnssray_cli_test(rays_megaplot_voxel_sum 0 "36 satellites above the mask, ([0-9]|[12][0-9]) usable\n"
    rays --map ${CMAKE_CURRENT_BINARY_DIR}/classify/mega.gvx ${skymap_at} --lla 45.29017,-78.64233,-20)
  gnssray_cli_test(rays_megaplot_skymap 0 "36 satellites above the mask, [0-9]+ usable, v_hat (1?[0-9]|2[0-9]|3[0-4])\\.[0-9]+\n"
    rays --map ${CMAKE_CURRENT_BINARY_DIR}/classify/mega.gvx ${skymap_at} --lla 45.29017,-78.64233,-20 --model skymap)
  set_tests_properties(cli_rays_megaplot_voxel_sum cli_rays_megaplot_skymap PROPERTIES FIXTURES_REQUIRED megaplot_classified)
endif()
