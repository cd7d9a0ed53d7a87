# gnssray classify: bad input and a real file read back with laspy (docs/classify.md).
set(CLS_DIR ${CMAKE_CURRENT_BINARY_DIR}/classify)
file(MAKE_DIRECTORY ${CLS_DIR})
file(WRITE ${CLS_DIR}/sparse.xyz "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 2 1\n")
gnssray_cli_test(classify_no_input 2 "no input point clouds" classify -o ${CLS_DIR}/x.las)
gnssray_cli_test(classify_bad_output_extension 2 "LAS \\(.las\\) or LAZ \\(.laz\\)" classify ${CLS_DIR}/sparse.xyz -o ${CLS_DIR}/x.txt)
gnssray_cli_test(classify_bad_knn 2 "--knn" classify ${CLS_DIR}/sparse.xyz -o ${CLS_DIR}/x.las --knn 2)
gnssray_cli_test(classify_bad_roof_margin 2 "--roof-margin" classify ${CLS_DIR}/sparse.xyz -o ${CLS_DIR}/x.las --roof-margin 0)
gnssray_cli_test(classify_bad_slope_margin 2 "--slope-margin" classify ${CLS_DIR}/sparse.xyz -o ${CLS_DIR}/x.las --slope-margin 91)
gnssray_cli_test(classify_too_sparse 1 "fewer than the 50 neighbours" classify ${CLS_DIR}/sparse.xyz --crs enu:45,7,0
  -o ${CLS_DIR}/sparse.las)
file(WRITE ${CLS_DIR}/nan.xyz "0 0 0\n1 0 nan\n")
gnssray_cli_test(classify_nan_coordinate 1 "nan|finite|NaN" classify ${CLS_DIR}/nan.xyz --crs enu:45,7,0 -o ${CLS_DIR}/nan.las)

set(CLS_HOUSE ${GNSSRAY_SHARED}/lidar/house.laz)
# laspy (with lazrs for LAZ) is in the project's Python environment (scripts/setup.sh), whose
# interpreter cmake/python.cmake found as Python_EXECUTABLE; elsewhere the checks skip (77).
find_package(Python3 COMPONENTS Interpreter)
if(DEFINED Python_EXECUTABLE)
  set(CLS_PYTHON ${Python_EXECUTABLE})
else()
  set(CLS_PYTHON ${Python3_EXECUTABLE})
endif()
if(EXISTS ${CLS_HOUSE} AND Python3_FOUND AND GNSSRAY_WITH_LAZ)
  gnssray_cli_test(classify_house 0 "building: truth 1591, " classify ${CLS_HOUSE} -o ${CLS_DIR}/house.las --evaluate --quiet)
  set_tests_properties(cli_classify_house PROPERTIES FIXTURES_SETUP classified_house)
  gnssray_cli_test(classify_house_laz 0 "wrote: +[^\n]*house.laz" classify ${CLS_HOUSE} -o ${CLS_DIR}/house.laz --quiet)
  set_tests_properties(cli_classify_house_laz PROPERTIES FIXTURES_SETUP classified_house_laz)
  add_test(NAME classify_house_laspy COMMAND ${CLS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_classify_las.py
    ${CLS_DIR}/house.las 57084)
  set_tests_properties(classify_house_laspy PROPERTIES FIXTURES_REQUIRED classified_house SKIP_RETURN_CODE 77)
  # The LAZ output read back by laspy (lazrs) holds the LAS output's points, field for field.
  add_test(NAME classify_house_laz_laspy COMMAND ${CLS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_classify_las.py
    ${CLS_DIR}/house.laz 57084 ${CLS_DIR}/house.las)
  set_tests_properties(classify_house_laz_laspy PROPERTIES FIXTURES_REQUIRED "classified_house;classified_house_laz"
    SKIP_RETURN_CODE 77)
endif()

set(CLS_MEGA ${GNSSRAY_SHARED}/lidar/Megaplot.laz)
if(EXISTS ${CLS_MEGA} AND GNSSRAY_WITH_LAZ)
  # The forest plot puts its canopy in class 1: without --classify the foliage layer is empty.
  gnssray_cli_test(voxelize_megaplot_unclassified 0 "voxels: +building 0, foliage 0 " voxelize ${CLS_MEGA}
    -o ${CLS_DIR}/mega0.gvx --quiet)
  gnssray_cli_test(voxelize_megaplot_classify 0 "voxels: +building [0-9]+, foliage [1-9][0-9][0-9][0-9]+ " voxelize
    ${CLS_MEGA} -o ${CLS_DIR}/mega.gvx --classify --quiet)
  set_tests_properties(cli_voxelize_megaplot_classify PROPERTIES FIXTURES_SETUP megaplot_classified)
  gnssray_cli_test(info_megaplot_delta_channel 0 "layer foliage: [0-9]+ voxels[^\n]*\n  channel delta: 1 x f32" info
    ${CLS_DIR}/mega.gvx)
  set_tests_properties(cli_info_megaplot_delta_channel PROPERTIES FIXTURES_REQUIRED megaplot_classified)
endif()
