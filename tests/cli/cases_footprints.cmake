# gnssray extrude, footprints given to --mesh, object roles in mesh-info, and the lidar heights
# against numpy (check_extrude_lidar.py).
set(FP_DIR ${CMAKE_CURRENT_BINARY_DIR}/footprints)
file(MAKE_DIRECTORY ${FP_DIR})
set(FP_KML ${GNSSRAY_SHARED}/urban/ramat-gan/building3d.kml)

gnssray_cli_test(extrude_no_files 2 "expected one or more footprint files" extrude -o ${FP_DIR}/x.json)
gnssray_cli_test(extrude_bad_order 2 "--heights-from/--bases-from: height sources: unknown source 'roof'"
  extrude ${FP_DIR}/absent.geojson --heights-from roof -o ${FP_DIR}/x.json)
gnssray_cli_test(extrude_missing_file 1 "absent.kml: cannot open the file" extrude ${FP_DIR}/absent.kml -o ${FP_DIR}/x.json)
file(WRITE ${FP_DIR}/triangle.obj "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
gnssray_cli_test(extrude_model_is_no_footprint 1 "is a city model \\(Wavefront OBJ\\), not footprints"
  extrude ${FP_DIR}/triangle.obj -o ${FP_DIR}/x.json)

if(EXISTS ${FP_KML})
  # The towers: 17 Placemarks, their relativeToGround altitudes the heights, the base 31 m above EGM96.
  gnssray_cli_test(extrude_ramat_gan 0
    "wrote [^\n]*towers.json: 17 buildings\nfootprints: 17 read, 17 extruded, 0 skipped\nheights from: geometry 17\nbases from: fixed 17\ncrs: EPSG:9707"
    extrude ${FP_KML} --ground-height 31 -o ${FP_DIR}/towers.json --quiet)
  set_tests_properties(cli_extrude_ramat_gan PROPERTIES FIXTURES_SETUP ramat_gan_towers)
  gnssray_cli_test(extrude_ramat_gan_no_base 2 "no source for the buildings' bases" extrude ${FP_KML} -o ${FP_DIR}/y.json)
  gnssray_cli_test(mesh_info_kml 0 "format: CityJSON 2.0 \\(extruded from KML footprints\\)\n.*roles \\(objects / triangles\\): obstacle 17 / [0-9]+ foliage 0 / 0 terrain 0 / 0\nobject types: Building 17 \\(obstacle\\)\n.*footprints: 17 read, 17 extruded"
    mesh-info ${FP_KML} --ground-height 31)
  # The same forecast from the KML on the fly and from the model `extrude` wrote: forecast.csv
  # equal byte for byte.
  set(FP_PLAN ${FP_DIR}/plan.csv)
  file(WRITE ${FP_PLAN} "lat,lon,name\n32.0836,34.8028,A\n32.0832,34.8034,B\n32.0842,34.8020,C\n32.0828,34.8010,D\n")
  foreach(model IN ITEMS kml json)
    if(model STREQUAL "kml")
      set(fp_mesh ${FP_KML})
    else()
      set(fp_mesh ${FP_DIR}/towers.json)
    endif()
    gnssray_cli_test(forecast_towers_${model} 0 "forecast: 4 waypoints x 2 altitudes \\(msl\\) x 7 times" forecast
      --mesh ${fp_mesh} --ground-height 31 --orbits nominal --plan ${FP_PLAN} --altitudes 32.5,40 --msl
      --start 2025-10-05T08:30:00Z --end 2025-10-05T09:30:00Z --step 10min --quiet -o ${FP_DIR}/forecast_${model})
    set_tests_properties(cli_forecast_towers_${model} PROPERTIES FIXTURES_REQUIRED ramat_gan_towers
      FIXTURES_SETUP towers_forecast_${model})
  endforeach()
  add_test(NAME cli_forecast_kml_equals_json
    COMMAND ${CMAKE_COMMAND} -E compare_files ${FP_DIR}/forecast_kml/forecast.csv ${FP_DIR}/forecast_json/forecast.csv)
  set_tests_properties(cli_forecast_kml_equals_json PROPERTIES LABELS "cli"
    FIXTURES_REQUIRED "towers_forecast_kml;towers_forecast_json")
endif()

if(EXISTS ${GNSSRAY_SHARED}/mesh/dummy_v1.1.json)
  # cjio's dummy model holds every kind of city object: its roles and types are listed.
  gnssray_cli_test(mesh_info_roles 0 "roles \\(objects / triangles\\): obstacle [1-9][0-9]* / [0-9]+ foliage [1-9][0-9]* / [0-9]+ terrain [1-9][0-9]* / [0-9]+\nobject types: .*SolitaryVegetationObject 1 \\(foliage\\) TINRelief 1 \\(terrain\\) WaterBody 2 \\(terrain\\)"
    mesh-info ${GNSSRAY_SHARED}/mesh/dummy_v1.1.json)
  gnssray_cli_test(mesh_info_role_override 0 "SolitaryVegetationObject 1 \\(obstacle\\) TINRelief 1 \\(obstacle\\)"
    mesh-info ${GNSSRAY_SHARED}/mesh/dummy_v1.1.json --role SolitaryVegetationObject=obstacle --role TINRelief=obstacle)
  gnssray_cli_test(mesh_info_bad_role 2 "--role: object role 'PlantCover=tree': expected TYPE=ROLE"
    mesh-info ${GNSSRAY_SHARED}/mesh/dummy_v1.1.json --role PlantCover=tree)
endif()

# numpy and laspy: the project's Python (cmake/python.cmake: /opt/gnssray-venv), else the system's.
if(DEFINED Python_EXECUTABLE)
  set(FP_PYTHON ${Python_EXECUTABLE})
else()
  find_package(Python3 COMPONENTS Interpreter)
  set(FP_PYTHON ${Python3_EXECUTABLE})
endif()
set(FP_LAZ ${GNSSRAY_SHARED}/lidar/house.laz)
if(EXISTS ${FP_LAZ} AND FP_PYTHON AND GNSSRAY_WITH_LAZ)
  add_test(NAME cli_extrude_lidar_vs_numpy COMMAND ${FP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_extrude_lidar.py
    $<TARGET_FILE:gnssray_cli> ${FP_DIR}/lidar ${FP_LAZ})
  set_tests_properties(cli_extrude_lidar_vs_numpy PROPERTIES LABELS "cli;data" SKIP_RETURN_CODE 77
    PASS_REGULAR_EXPRESSION "roofs and bases within 0.1 m of numpy")
endif()

# --dem and --canopy without any lidar: a flat DEM at 31 m above EGM96 (an ESRI ASCII grid in UTM
# 36N, which GDAL reads as it reads a GeoTIFF) under the Ramat Gan towers, and a 20 m canopy.
set(FP_DEM ${FP_DIR}/flat.asc)
string(REPEAT "31 " 90 fp_dem_row)
string(REPEAT "${fp_dem_row}\n" 90 fp_dem_rows)
file(WRITE ${FP_DEM} "ncols 90\nnrows 90\nxllcorner 669700\nyllcorner 3550700\ncellsize 10\nNODATA_value -9999\n${fp_dem_rows}")
set(FP_CHM ${FP_DIR}/canopy.asc)
string(REPEAT "20 " 10 fp_chm_row)
string(REPEAT "${fp_chm_row}\n" 10 fp_chm_rows)
file(WRITE ${FP_CHM} "ncols 10\nnrows 10\nxllcorner 670050\nyllcorner 3551050\ncellsize 10\nNODATA_value -9999\n${fp_chm_rows}")
set(FP_RASTER_CRS --dem-crs EPSG:32636 --dem-heights orthometric)
if(EXISTS ${FP_KML})
  # The DEM as the towers' bases, and as the terrain of a forecast with a mesh and no map (AGL).
  gnssray_cli_test(extrude_dem_bases 0 "bases from: dem 17\n" extrude ${FP_KML} --dem ${FP_DEM} ${FP_RASTER_CRS}
    -o ${FP_DIR}/dem_towers.json --quiet)
  gnssray_cli_test(forecast_mesh_dem_agl 0 "forecast: 4 waypoints x 1 altitudes \\(agl\\).*terrain from [^\n]*flat.asc: AAIGrid"
    forecast --mesh ${FP_KML} --dem ${FP_DEM} ${FP_RASTER_CRS} --orbits nominal --plan ${FP_DIR}/plan.csv
    --altitudes 1.5 --agl --start 2025-10-05T08:30:00Z --end 2025-10-05T08:40:00Z --step 10min -o ${FP_DIR}/forecast_dem)
  set_tests_properties(cli_forecast_mesh_dem_agl PROPERTIES FIXTURES_REQUIRED ramat_gan_towers)
endif()
gnssray_cli_test(rays_canopy_raster 0 "\n[A-Z][0-9]+,[0-9.]+,[0-9.]+,0,[1-9][0-9]*,0\\.000,[1-9].*canopy from [^\n]*canopy.asc: AAIGrid.*: 100 columns of foliage"
  rays --canopy ${FP_CHM} --canopy-crs EPSG:32636 --dem ${FP_DEM} ${FP_RASTER_CRS} --orbits nominal
  --at 2025-10-05T08:30:00Z --lla 32.0836,34.8028,51.7 --format csv)
gnssray_cli_test(rays_canopy_needs_ground 2 "a canopy layer needs the ground under it"
  rays --canopy ${FP_CHM} --canopy-crs EPSG:32636 --orbits nominal --at 2025-10-05T08:30:00Z --lla 32.0836,34.8028,51.7)
gnssray_cli_test(forecast_dem_outside 1 "does not cover the area needed" forecast --dem ${FP_DEM} ${FP_RASTER_CRS}
  --orbits nominal --plan ${PROJECT_SOURCE_DIR}/data/demo_corridor_plan.csv --altitudes 10 --agl
  --start 2025-10-05T08:30:00Z --end 2025-10-05T08:40:00Z -o ${FP_DIR}/forecast_far)

# Footprints without a CRS (an OGR CSV with a WKT column declares none): the error names the
# option of the command at hand, --crs for extrude and --mesh-crs where they stand for --mesh.
file(WRITE ${FP_DIR}/nocrs.csv "WKT,id,height\n\"POLYGON ((0 0,10 0,10 10,0 10,0 0))\",a,12\n")
gnssray_cli_test(extrude_footprints_without_crs 1 "nocrs.csv: declares no CRS. give the footprints' CRS \\(extrude --crs, or --mesh-crs"
  extrude ${FP_DIR}/nocrs.csv --height-field height --ground-height 0 -o ${FP_DIR}/nocrs.json)
gnssray_cli_test(mesh_info_footprints_without_crs 1 "nocrs.csv: declares no CRS. .*--mesh-crs where the footprints are a --mesh"
  mesh-info ${FP_DIR}/nocrs.csv --height-field height --ground-height 0)
