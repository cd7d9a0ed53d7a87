# Observations, validation and calibration from the command line; the real pairs need the shared
# data (the Orekit stations BADG and HNPT of 2016-02-13 with the ESA final orbit of that day).
find_package(Python3 COMPONENTS Interpreter)
set(OBS_BADG ${GNSSRAY_SHARED}/obs/orekit_2016-02-13/badg0440.16o.Z)
set(OBS_HNPT ${GNSSRAY_SHARED}/obs/orekit_2016-02-13/hnpt0440.16o.Z)
set(OBS_ESA ${GNSSRAY_SHARED}/orbits/esa18836.sp3)
set(OBS_F9P ${GNSSRAY_SHARED}/nmea/ublox-zed-f9p-nmea.log)
set(OBS_DIR ${CMAKE_CURRENT_BINARY_DIR}/obs_e2e)

gnssray_cli_test(observed_missing_file 1 "cannot|no such" observed ${CMAKE_CURRENT_BINARY_DIR}/no_such.rnx)
gnssray_cli_test(validate_needs_one_source 2 "exactly one of --obs FILE\\.\\.\\., --rinex FILE and --nmea FILE" validate --orbits nominal
  -o ${CMAKE_CURRENT_BINARY_DIR}/val_never)
gnssray_cli_test(validate_bad_threshold 2 "--threshold" validate --orbits nominal --rinex x.rnx --threshold 90
  -o ${CMAKE_CURRENT_BINARY_DIR}/val_never)
gnssray_cli_test(validate_bad_preset 2 "unknown validation preset" validate --orbits nominal --rinex x.rnx
  --preset nope -o ${CMAKE_CURRENT_BINARY_DIR}/val_never)

if(EXISTS ${OBS_F9P})
  gnssray_cli_test(observed_f9p 0 "2019-04-12T00:39:56.000Z,G10,S1C,34.000,24.0,284.0" observed ${OBS_F9P})
  # Two logs read as one (here the same log twice, overlapping entirely): each epoch once.
  gnssray_cli_test(validate_nmea_twice 0 "ublox-zed-f9p-nmea.log, [^:]*ublox-zed-f9p-nmea.log: 29 epochs" validate
    --orbits nominal --nmea ${OBS_F9P},${OBS_F9P} -o ${CMAKE_CURRENT_BINARY_DIR}/val_nmea_twice)
endif()
# Overlapping logs that disagree on an epoch (G05 at 42 dB-Hz in one, 38 in the other): an error
# naming the file and lines of both.
set(obs_overlap ${CMAKE_CURRENT_BINARY_DIR}/nmea_overlap)
file(WRITE ${obs_overlap}/a.nmea [=[
$GPGGA,004001.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,*44
$GPRMC,004001.00,A,4552.65403,S,17030.00668,E,0.0,,120419,,,A*68
$GPGSV,1,1,02,05,40,100,41,10,24,284,34*70
$GPGGA,004002.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,*47
$GPRMC,004002.00,A,4552.65403,S,17030.00668,E,0.0,,120419,,,A*6B
$GPGSV,1,1,02,05,40,100,42,10,24,284,34*73
]=])
file(WRITE ${obs_overlap}/b.nmea [=[
$GPGGA,004002.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,*47
$GPRMC,004002.00,A,4552.65403,S,17030.00668,E,0.0,,120419,,,A*6B
$GPGSV,1,1,02,05,40,100,38,10,24,284,34*7E
$GPGGA,004003.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,*46
$GPRMC,004003.00,A,4552.65403,S,17030.00668,E,0.0,,120419,,,A*6A
$GPGSV,1,1,02,05,40,100,43,10,24,284,34*72
]=])
gnssray_cli_test(validate_nmea_overlap_conflict 1
  "b.nmea:1: NMEA epoch 2019-04-12T00:40:02Z appears twice with different records \\(satellite G05: C/N0 \\(dB-Hz\\) 1C 42.0 vs 1C 38.0\\): [^ ]*a.nmea lines 4-6 and [^ ]*b.nmea lines 1-3"
  validate --orbits nominal --nmea ${obs_overlap}/a.nmea,${obs_overlap}/b.nmea -o ${CMAKE_CURRENT_BINARY_DIR}/val_never)
if(EXISTS ${OBS_BADG} AND EXISTS ${OBS_ESA})
  gnssray_cli_test(observed_badg 0 "2016-02-13T00:00:13.000Z,G02,S1,44.000" observed ${OBS_BADG})
  file(MAKE_DIRECTORY ${OBS_DIR})
  add_test(NAME e2e_validate_hnpt COMMAND $<TARGET_FILE:gnssray_cli> validate --orbits ${OBS_ESA} --rinex ${OBS_HNPT}
    --preset mask15-35dbhz -o ${OBS_DIR}/hnpt)
  set_tests_properties(e2e_validate_hnpt PROPERTIES FIXTURES_SETUP e2e_validate LABELS "e2e"
    PASS_REGULAR_EXPRESSION "tracked below the horizon: 0")
  gnssray_cli_test(calibrate_badg 0 "G S1: zenith" calibrate --orbits ${OBS_ESA} --rinex ${OBS_BADG} --systems G
    -o ${CMAKE_CURRENT_BINARY_DIR}/badg_params.json)
  if(Python3_FOUND)
    add_test(NAME e2e_validate_html_chromium COMMAND ${Python3_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/validation/html_chromium_test.py ${OBS_DIR}/hnpt)
    set_tests_properties(e2e_validate_html_chromium PROPERTIES FIXTURES_REQUIRED e2e_validate SKIP_RETURN_CODE 77
      LABELS "e2e;browser")
  endif()
endif()

# Issue 25's done-when: a phone among towers, calibrated on one walk and scored on the other, in
# the exact form of docs/validation.md (footprints extruded on the fly; the receiver's own
# directions, no orbits). The AUC of each direction is printed; the page is checked in Chromium.
set(URBAN ${GNSSRAY_SHARED}/urban/ramat-gan)
set(WALK_A ${URBAN}/bursa_rectangle7_route1/gnss_log_2025_10_05_11_31_48.nmea)
set(WALK_B ${URBAN}/bursa_rectangle7_route2/gnss_log_2025_10_05_11_40_41.nmea)
if(EXISTS ${WALK_A} AND EXISTS ${WALK_B})
  set(urban_common --directions receiver --route ${URBAN}/original_route.kml --snap-max 15 --mesh ${URBAN}/building3d.kml
    --ground-height 50 --agl 1.2 --reflections --quiet)
  foreach(pair "A;B" "B;A")
    list(GET pair 0 fit)
    list(GET pair 1 score)
    add_test(NAME e2e_urban_calibrate_${fit} COMMAND $<TARGET_FILE:gnssray_cli> calibrate --nmea ${WALK_${fit}}
      ${urban_common} -o ${OBS_DIR}/urban_params_${fit}.json)
    set_tests_properties(e2e_urban_calibrate_${fit} PROPERTIES FIXTURES_SETUP urban_params_${fit} LABELS "e2e"
      PASS_REGULAR_EXPRESSION "path-class: [0-9]+ tracked satellites \\(LOS [0-9]+, LOS\\+multipath [0-9]+, NLOS [0-9]+, NLOS-reflected")
    add_test(NAME e2e_urban_validate_${fit}${score} COMMAND $<TARGET_FILE:gnssray_cli> validate --nmea ${WALK_${score}}
      ${urban_common} --model ${OBS_DIR}/urban_params_${fit}.json -o ${OBS_DIR}/urban_${fit}${score})
    set_tests_properties(e2e_urban_validate_${fit}${score} PROPERTIES FIXTURES_REQUIRED urban_params_${fit}
      FIXTURES_SETUP urban_${fit}${score} LABELS "e2e"
      PASS_REGULAR_EXPRESSION "predicted C/N0\\): AUC 0\\.[0-9]+")
  endforeach()
  if(Python3_FOUND)
    add_test(NAME e2e_urban_validate_html_chromium COMMAND ${Python3_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/validation/html_chromium_test.py ${OBS_DIR}/urban_AB)
    set_tests_properties(e2e_urban_validate_html_chromium PROPERTIES FIXTURES_REQUIRED urban_AB SKIP_RETURN_CODE 77
      LABELS "e2e;browser")
  endif()
  gnssray_cli_test(observed_rinex4 0 "RINEX 4.01, 192 epochs" observed
    ${URBAN}/bursa_rectangle7_route1/gnss_log_2025_10_05_11_31_48.25o -o ${OBS_DIR}/rinex4.csv)
endif()
gnssray_cli_test(validate_orbits_or_receiver 2 "or give --directions receiver" validate --nmea x.nmea -o
  ${CMAKE_CURRENT_BINARY_DIR}/val_never2)
