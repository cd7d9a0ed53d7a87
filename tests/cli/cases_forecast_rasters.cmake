# Grid forecasts write GeoTIFFs (issue 15): over the synthetic wall map (cases_raycast.cmake makes
# it) with a grid reaching beyond the map (ellipsoidal altitudes, so the outside points have
# estimates and the rasters nodata there), checked with GDAL's tools against summary.csv and
# forecast.csv (check_forecast_rasters.py); the streamed sweep writes the same bytes.
set(fr_map ${CMAKE_CURRENT_BINARY_DIR}/synth/wall.gvx)
set(fr_dir ${CMAKE_CURRENT_BINARY_DIR}/forecast_rasters)
set(fr_args forecast --map ${fr_map} --orbits nominal --grid 37.08595,-76.3802,37.0863,-76.3796,4
  --altitudes 1.5,12 --ellipsoidal --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z --step 10min --quiet)
find_program(GDALINFO gdalinfo)
find_program(GDAL_TRANSLATE gdal_translate)
find_program(GDALTRANSFORM gdaltransform)
set(fr_python /opt/gnssray-venv/bin/python) # numpy
if(GDALINFO AND GDAL_TRANSLATE AND GDALTRANSFORM AND EXISTS ${fr_python})
  gnssray_cli_test(forecast_rasters_utm 0
    "rasters \\(14 x 10 px, EPSG:32618 WGS 84 / UTM zone 18N\\): .*summary_1.5m.tif .*usable_1.5m.tif .*summary_12m.tif .*usable_12m.tif"
    ${fr_args} --raster-epochs -o ${fr_dir}/utm)
  gnssray_cli_test(forecast_rasters_streamed 0 "streamed in .*rasters \\(14 x 10 px, EPSG:32618"
    ${fr_args} --raster-epochs --stream-above 0 -o ${fr_dir}/streamed)
  gnssray_cli_test(forecast_rasters_web_mercator 0 "rasters \\(14 x 10 px, EPSG:3857 WGS 84 / Pseudo-Mercator\\)"
    ${fr_args} --raster-crs epsg:3857 -o ${fr_dir}/mercator)
  set_tests_properties(cli_forecast_rasters_utm cli_forecast_rasters_streamed cli_forecast_rasters_web_mercator
    PROPERTIES FIXTURES_REQUIRED synth_wall_gvx FIXTURES_SETUP forecast_rasters)
  foreach(case utm mercator)
    set(fr_epsg 32618)
    set(fr_more --epochs)
    if(case STREQUAL "mercator")
      set(fr_epsg 3857)
      set(fr_more)
    endif()
    add_test(NAME cli_forecast_rasters_${case}_equal_summary COMMAND ${fr_python}
      ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_forecast_rasters.py $<TARGET_FILE:gnssray_cli> ${fr_map} ${fr_dir}/${case}
      ${fr_epsg} ${fr_more})
    set_tests_properties(cli_forecast_rasters_${case}_equal_summary PROPERTIES FIXTURES_REQUIRED forecast_rasters
      LABELS "cli" PASS_REGULAR_EXPRESSION "rasters equal summary.csv.*: 2 altitudes, 14 x 10 px, 70 points with values, 210 nodata")
  endforeach()
  # Open sky across the equator: the points' box is centred 3.2 m south of it (zone 18S), so the
  # northern row's northings exceed 10,000 km (GeographicLib gives them without the southern false
  # northing, which the projection adds).
  gnssray_cli_test(forecast_rasters_equator 0 "rasters \\(4 x 4 px, EPSG:32718 WGS 84 / UTM zone 18S\\)"
    forecast --orbits nominal --grid -0.0003,-75.0003,0.0003,-74.9997,20 --altitudes 0 --ellipsoidal
    --times 2026-01-01T00:00:00Z --quiet -o ${fr_dir}/equator)
  set_tests_properties(cli_forecast_rasters_equator PROPERTIES FIXTURES_SETUP forecast_rasters_equator)
  add_test(NAME cli_forecast_rasters_equator_equal_summary COMMAND ${fr_python}
    ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_forecast_rasters.py $<TARGET_FILE:gnssray_cli> - ${fr_dir}/equator 32718)
  set_tests_properties(cli_forecast_rasters_equator_equal_summary PROPERTIES FIXTURES_REQUIRED forecast_rasters_equator
    LABELS "cli" PASS_REGULAR_EXPRESSION "1 altitudes, 4 x 4 px, 16 points with values, 0 nodata")
  foreach(f summary_1.5m.tif usable_1.5m.tif summary_12m.tif usable_12m.tif summary.csv)
    add_test(NAME cli_forecast_rasters_streamed_equals_${f} COMMAND ${CMAKE_COMMAND} -E compare_files
      ${fr_dir}/utm/${f} ${fr_dir}/streamed/${f})
    set_tests_properties(cli_forecast_rasters_streamed_equals_${f} PROPERTIES FIXTURES_REQUIRED forecast_rasters
      LABELS "cli")
  endforeach()
endif()
gnssray_cli_test(forecast_raster_crs_unknown 2 "--raster-crs: EPSG:999999 is not a CRS known to GDAL/PROJ"
  ${fr_args} --raster-crs EPSG:999999 -o ${fr_dir}/never)
gnssray_cli_test(forecast_raster_crs_malformed 2 "--raster-crs: expected a CRS as EPSG:CODE such as EPSG:32610, got 'UTM18N'"
  ${fr_args} --raster-crs UTM18N -o ${fr_dir}/never)
gnssray_cli_test(forecast_rasters_need_grid 2 "--raster-crs and --raster-epochs need --grid" forecast --orbits nominal
  --plan ${PROJECT_SOURCE_DIR}/data/demo_corridor_plan.csv --ellipsoidal --raster-epochs
  --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z -o ${fr_dir}/never)

# A later forecast into the same folder removes the outputs of an earlier one that it does not
# rewrite, and says so: a grid's GeoTIFFs, after which a plan forecast (no rasters) writes there.
gnssray_cli_test(forecast_stale_grid 0 "usable_12m.tif" ${fr_args} --raster-epochs -o ${fr_dir}/stale)
set_tests_properties(cli_forecast_stale_grid PROPERTIES FIXTURES_REQUIRED synth_wall_gvx
  FIXTURES_SETUP forecast_stale_grid)
gnssray_cli_test(forecast_stale_rasters_removed 0
  "removed from .*/stale the files of an earlier forecast that this one does not write: summary_1.5m.tif summary_12m.tif usable_1.5m.tif usable_12m.tif"
  forecast --orbits nominal --plan ${PROJECT_SOURCE_DIR}/data/demo_corridor_plan.csv --altitudes 1.5 --ellipsoidal
  --start 2026-01-01T00:00:00Z --end 2026-01-01T00:10:00Z -o ${fr_dir}/stale)
set_tests_properties(cli_forecast_stale_rasters_removed PROPERTIES FIXTURES_REQUIRED forecast_stale_grid)

# On real data (cases_forecast.cmake's Autzen grid, AGL altitudes over the survey's terrain, Wuhan
# orbits): the same checks, and the streamed sweep's rasters byte-identical to the in-memory ones.
set(fr_e2e ${CMAKE_CURRENT_BINARY_DIR}/forecast_e2e)
if(EXISTS ${GNSSRAY_SHARED}/lidar/autzen_class.las AND EXISTS ${GNSSRAY_SHARED}/orbits/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3
   AND GDALINFO AND GDAL_TRANSLATE AND GDALTRANSFORM AND EXISTS ${fr_python})
  add_test(NAME e2e_forecast_rasters_equal_summary COMMAND ${fr_python}
    ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_forecast_rasters.py $<TARGET_FILE:gnssray_cli> ${fr_e2e}/autzen.gvx
    ${fr_e2e}/out 32610)
  set_tests_properties(e2e_forecast_rasters_equal_summary PROPERTIES FIXTURES_REQUIRED "e2e_map;e2e_forecast"
    LABELS "e2e" PASS_REGULAR_EXPRESSION "rasters equal summary.csv: 3 altitudes, 13 x 6 px, 234 points with values")
  foreach(alt 0 15 30)
    add_test(NAME e2e_forecast_streamed_equals_summary_${alt}m.tif COMMAND ${CMAKE_COMMAND} -E compare_files
      ${fr_e2e}/out/summary_${alt}m.tif ${fr_e2e}/out_streamed/summary_${alt}m.tif)
    set_tests_properties(e2e_forecast_streamed_equals_summary_${alt}m.tif PROPERTIES
      FIXTURES_REQUIRED "e2e_forecast;e2e_streamed" LABELS "e2e")
  endforeach()
endif()
