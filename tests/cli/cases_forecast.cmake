# End to end on real data: voxelize a real survey, forecast over it with a real orbit file, then
# check sampled estimates against gnssray rays and the HTML page in headless Chromium.
find_package(Python3 COMPONENTS Interpreter)
set(AUTZEN ${GNSSRAY_SHARED}/lidar/autzen_class.las)
set(WUM2 ${GNSSRAY_SHARED}/orbits/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3)
set(FC_DIR ${CMAKE_CURRENT_BINARY_DIR}/forecast_e2e)
if(EXISTS ${AUTZEN} AND EXISTS ${WUM2} AND Python3_FOUND)
  file(MAKE_DIRECTORY ${FC_DIR})
  add_test(NAME e2e_voxelize_autzen COMMAND $<TARGET_FILE:gnssray_cli> voxelize ${AUTZEN} -o ${FC_DIR}/autzen.gvx --quiet)
  set_tests_properties(e2e_voxelize_autzen PROPERTIES FIXTURES_SETUP e2e_map LABELS "e2e")
  add_test(NAME e2e_forecast_autzen COMMAND $<TARGET_FILE:gnssray_cli> forecast --map ${FC_DIR}/autzen.gvx
    --orbits ${WUM2} --grid 44.0501,-123.0730,44.0513,-123.0692,25 --altitudes 0:30:15 --agl
    --start 2019-04-12T18:00:00Z --end 2019-04-12T19:00:00Z --step 15min --systems GRE --quiet -o ${FC_DIR}/out)
  set_tests_properties(e2e_forecast_autzen PROPERTIES FIXTURES_REQUIRED e2e_map FIXTURES_SETUP e2e_forecast LABELS "e2e")
  # The same forecast streamed block by block (--stream-above 0), one waypoint per block: every
  # file byte-identical to the one the in-memory sweep wrote, and no forecast.html.
  add_test(NAME e2e_forecast_autzen_streamed COMMAND $<TARGET_FILE:gnssray_cli> forecast --map ${FC_DIR}/autzen.gvx
    --orbits ${WUM2} --grid 44.0501,-123.0730,44.0513,-123.0692,25 --altitudes 0:30:15 --agl
    --start 2019-04-12T18:00:00Z --end 2019-04-12T19:00:00Z --step 15min --systems GRE --quiet --stream-above 0
    --stream-block 1 -o ${FC_DIR}/out_streamed)
  set_tests_properties(e2e_forecast_autzen_streamed PROPERTIES FIXTURES_REQUIRED e2e_map FIXTURES_SETUP e2e_streamed
    LABELS "e2e" PASS_REGULAR_EXPRESSION "in [0-9]+ blocks of 1 waypoints, streamed in .*orbits: SP3 file WUM.*no forecast.html above --stream-above 0")
  foreach(f forecast.csv summary.csv forecast.geojson forecast.kml)
    add_test(NAME e2e_forecast_streamed_equals_${f} COMMAND ${CMAKE_COMMAND} -E compare_files ${FC_DIR}/out/${f}
      ${FC_DIR}/out_streamed/${f})
    set_tests_properties(e2e_forecast_streamed_equals_${f} PROPERTIES FIXTURES_REQUIRED "e2e_forecast;e2e_streamed"
      LABELS "e2e")
  endforeach()
  add_test(NAME e2e_forecast_equals_rays COMMAND ${Python3_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/forecast/forecast_vs_rays_test.py $<TARGET_FILE:gnssray_cli> ${FC_DIR}/out
    ${FC_DIR}/autzen.gvx ${WUM2} -- --systems GRE)
  set_tests_properties(e2e_forecast_equals_rays PROPERTIES FIXTURES_REQUIRED e2e_forecast LABELS "e2e")
  add_test(NAME e2e_forecast_html_chromium COMMAND ${Python3_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/forecast/html_chromium_test.py ${FC_DIR}/out)
  set_tests_properties(e2e_forecast_html_chromium PROPERTIES FIXTURES_REQUIRED e2e_forecast SKIP_RETURN_CODE 77
    LABELS "e2e;browser")
endif()

gnssray_cli_test(forecast_no_plan 2 "give exactly one of --plan" forecast --orbits nominal --ellipsoidal
  --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z -o ${CMAKE_CURRENT_BINARY_DIR}/fc_bad)
gnssray_cli_test(forecast_agl_without_map 1 "terrain model" forecast --orbits nominal --grid 37,-76,37.001,-75.999,50
  --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z -o ${CMAKE_CURRENT_BINARY_DIR}/fc_bad)
gnssray_cli_test(forecast_open_sky 0 "open .*forecast.html" forecast --orbits nominal --grid 37,-76,37.001,-75.999,50
  --ellipsoidal --altitudes 0,100 --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z --quiet
  -o ${CMAKE_CURRENT_BINARY_DIR}/fc_open)
gnssray_cli_test(forecast_bad_classes 2 "--classes" forecast --orbits nominal --grid 37,-76,37.001,-75.999,50
  --ellipsoidal --classes 8,5,11 --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z -o ${CMAKE_CURRENT_BINARY_DIR}/fc_bad)
gnssray_cli_test(forecast_missing_plan_file 1 "nope.csv" forecast --orbits nominal --plan nope.csv --ellipsoidal
  --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z -o ${CMAKE_CURRENT_BINARY_DIR}/fc_bad)
if(EXISTS ${WUM2})
  gnssray_cli_test(forecast_outside_coverage 1 "outside the orbit coverage" forecast --orbits ${WUM2}
    --grid 37,-76,37.001,-75.999,50 --ellipsoidal --start 2019-04-13T00:00:00Z --end 2019-04-13T02:00:00Z
    -o ${CMAKE_CURRENT_BINARY_DIR}/fc_bad)
endif()
gnssray_cli_test(rays_missing_map 1 "no_map.gvx" rays --map no_map.gvx --orbits nominal --at 2026-01-01T00:00:00Z
  --lla 37,-76,0)
gnssray_cli_test(skyplot_bad_extension 2 "ending in .svg, .png or .pdf" skyplot --map x.gvx --orbits nominal --at 2026-01-01T00:00:00Z
  --lla 37,-76,0 -o sky.jpg)

# Issue 10: the probabilistic model adds the DOP-distribution columns (the default columns are
# checked byte for byte by tests/regression).
gnssray_cli_test(forecast_probabilistic_columns 0 "wrote .*forecast.csv" forecast --orbits nominal
  --grid 37,-76,37.0005,-75.9995,40 --ellipsoidal --altitudes 10 --times 2026-01-01T00:00:00Z --model probabilistic
  --quiet -o ${CMAKE_CURRENT_BINARY_DIR}/forecast_probabilistic)
gnssray_cli_test(forecast_probabilistic_bad_option 2 "p_thin, p_dense and ratio must lie in \\[0, 1\\]" forecast
  --orbits nominal --grid 37,-76,37.0005,-75.9995,40 --ellipsoidal --altitudes 10 --times 2026-01-01T00:00:00Z
  --model probabilistic:ratio=1.5 -o ${CMAKE_CURRENT_BINARY_DIR}/never)
gnssray_cli_test(forecast_integrity_without_mesh 2 "--integrity needs --mesh" forecast --orbits nominal
  --grid 37,-76,37.001,-75.999,50 --ellipsoidal --integrity --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z
  -o ${CMAKE_CURRENT_BINARY_DIR}/fc_bad)

# The map under the forecast: a headless-Chromium screenshot of the demo's page shows canopy
# under the waypoints in the trees and none under those in the clearing (synthetic data only).
if(Python3_FOUND)
  add_test(NAME forecast_map_chromium COMMAND ${Python3_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/forecast/map_chromium_test.py $<TARGET_FILE:gnssray_cli>
    ${PROJECT_SOURCE_DIR}/data/demo_corridor_plan.csv ${CMAKE_CURRENT_BINARY_DIR}/forecast_map)
  set_tests_properties(forecast_map_chromium PROPERTIES SKIP_RETURN_CODE 77 LABELS "browser")
endif()

# The page's 3-D view, charts and P(fix) colours in headless Chromium (DevTools protocol): no
# console error, no network request, charts and colours equal forecast.csv / summary.csv.
if(Python3_FOUND)
  add_test(NAME forecast_page_chromium COMMAND ${Python3_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/forecast/page_chromium_test.py $<TARGET_FILE:gnssray_cli>
    ${PROJECT_SOURCE_DIR}/data/demo_corridor_plan.csv ${CMAKE_CURRENT_BINARY_DIR}/forecast_page)
  set_tests_properties(forecast_page_chromium PROPERTIES SKIP_RETURN_CODE 77 LABELS "browser" TIMEOUT 600)
endif()
