# Orbit sources beyond SP3 (issue 23): a RINEX navigation file, a YUMA almanac and two-line
# elements through every command that takes --orbits, orbits-info for every kind, the class and
# age in the outputs, and the errors. Fixtures: tests/data/orbits/ (make_fixtures.py says how
# they were written from brdc1820.10n); the synthetic wall map of cases_raycast.cmake.
set(os_data ${PROJECT_SOURCE_DIR}/tests/data/orbits)
set(os_dir ${CMAKE_CURRENT_BINARY_DIR}/orbit_sources)
file(MAKE_DIRECTORY ${os_dir})
set(os_yuma ${os_data}/brdc1820_noon.yuma)
set(os_tle ${os_data}/brdc1820_noon.tle)
set(os_nav ${GNSSRAY_SHARED}/nav/brdc1820.10n)
set(os_at --at 2010-07-01T12:30:00Z)
set(os_synth ${CMAKE_CURRENT_BINARY_DIR}/synth) # the wall map of cases_raycast.cmake (fixture synth_wall_gvx)
set(os_wall --map ${os_synth}/wall.gvx --lla 37.0861,-76.3799,1.5)

# orbits-info: every kind, told by its content.
gnssray_cli_test(orbits_info_yuma 0
  "format         YUMA almanac.*class          almanac.*week           week 566 \\(modulo 1024\\) read as GPS week 1590 starting 2010-06-27, the one nearest the time asked 2010-07-01.*satellites     28 \\(GPS 28\\)"
  orbits-info ${os_yuma} --at 2010-07-01T00:00:00Z)
gnssray_cli_test(orbits_info_sem 0 "format         SEM almanac.*records        28" orbits-info ${os_data}/brdc1820_noon.sem
  --at 2010-07-01T00:00:00Z)
gnssray_cli_test(orbits_info_galileo_xml 0
  "format         Galileo almanac XML almanac.*read as GPS week 1590 starting 2010-06-27, the one nearest the issue date.*Galileo 8"
  orbits-info ${os_data}/galileo_test.xml)
gnssray_cli_test(orbits_info_tle 0 "format         two-line elements \\(SGP4\\).*class          TLE.*satellites     28"
  orbits-info ${os_tle})
gnssray_cli_test(orbits_info_rinex3 0
  "RINEX 3.04 navigation \\(mixed\\).*satellites     11 \\(GPS 4, GLONASS 3, Galileo 1, BeiDou 2, QZSS 1\\).*skipped        1 records \\(SBAS 1\\)"
  orbits-info ${os_data}/mixed_304.rnx)
gnssray_cli_test(orbits_info_rinex4 0 "RINEX 4.01 navigation.*skipped        5 records \\(EOP 1, G CNAV 1, ION 1, S SBAS 1, STO 1\\)"
  orbits-info ${os_data}/mixed_401.rnx)
gnssray_cli_test(orbits_info_unknown_file 1 "README.md:1: not an orbit source gnssray reads: expected SP3, RINEX navigation"
  orbits-info ${os_data}/README.md)
gnssray_cli_test(orbits_info_nominal_and_file 2 "nominal constellations cannot be combined with orbit files"
  orbits-info nominal ${os_yuma})
if(EXISTS ${os_nav})
  gnssray_cli_test(orbits_info_nav 0
    "RINEX 2.00 navigation \\(GPS\\).*class          broadcast.*unhealthy      G01 \\(13 records\\).*brdc1820.10n:937: record of G01 at 2010-07-01T06:00:00 GPST dropped"
    orbits-info ${os_nav})
  gnssray_cli_test(orbits_info_merged_classes 0 "merged: SP3 file igs15904.sp3 \\+ RINEX navigation file brdc1820.10n \\+ YUMA almanac brdc1820_noon.yuma\n  classes        precise \\+ broadcast \\+ almanac"
    orbits-info ${os_nav} ${GNSSRAY_SHARED}/orbits/igs15904.sp3 ${os_yuma} --at 2010-07-01T00:00:00Z)
  gnssray_cli_test(orbits_info_nav_outside 1 "time 2010-07-03T00:00:00Z is outside the orbit coverage 2010-06-30T21:59:45Z to 2010-07-02T01:59:29Z \\(2010-06-30T22:00:00 GPST to 2010-07-02T01:59:44 GPST\\) of RINEX navigation file brdc1820.10n"
    sats --orbits ${os_nav} --at 2010-07-03T00:00:00Z --lla 0,0,0)
endif()
# A malformed navigation file: one line naming the file, the line and the field.
file(WRITE ${os_dir}/bad.rnx
  "     3.04           N: GNSS NAV DATA    G                   RINEX VERSION / TYPE\n"
  "                                                            END OF HEADER\n"
  "G05 2010 07 01 12 00 00-1.079495996240E-05-2.728484105320E-12 0.000000000000E+00\n"
  "     2.700000000000E+01-1.350000000000E+01 4.9119903184O0E-09-2.982626650070E+00\n"
  "    -6.780028343200E-07 1.814650255250E-03 6.489455699920E-06 5.153730293270E+03\n"
  "     3.887520000000E+05-8.009374141690E-08-2.149377027320E-01-2.980232238770E-08\n"
  "     9.581185241570E-01 2.550937500000E+02 2.429345783550E-01-8.138910446860E-09\n"
  "    -3.078699668770E-10 1.000000000000E+00 1.590000000000E+03 0.000000000000E+00\n"
  "     2.000000000000E+00 0.000000000000E+00-8.847564458850E-09 2.700000000000E+01\n"
  "     3.822000000000E+05 0.000000000000E+00 0.000000000000E+00 0.000000000000E+00\n")
gnssray_cli_test(orbits_bad_nav_field 1 "bad.rnx:4: expected a number \\(Delta n, rad/s\\) in columns 43-61, got ' 4.9119903184O0E-09'"
  orbits-info ${os_dir}/bad.rnx)

# sats and dop: the class and the age in the context line.
gnssray_cli_test(sats_yuma 0 "orbits: YUMA almanac brdc1820_noon.yuma \\(almanac 0.0 days old\\)"
  sats --orbits ${os_yuma} ${os_at} --lla 49.1442,12.8789,666)
gnssray_cli_test(sats_tle 0 "orbits: TLE file brdc1820_noon.tle \\(TLE 0.0 days old\\)"
  sats --orbits ${os_tle} ${os_at} --lla 49.1442,12.8789,666)
gnssray_cli_test(sats_yuma_stale 0 "almanac 19.0 days old, beyond the 7 days it is good for.*APPROXIMATE"
  sats --orbits ${os_yuma} --at 2010-07-20T12:00:00Z --lla 49.1442,12.8789,666)
gnssray_cli_test(dop_yuma 0 "\"orbits\": \"YUMA almanac brdc1820_noon.yuma \\(almanac 0.0 days old\\)\",\n *\"approximate\": false"
  dop --orbits ${os_yuma} --lla 49.1442,12.8789,666 --start 2010-07-01T12:00:00Z --end 2010-07-01T13:00:00Z --format json)
gnssray_cli_test(dop_tle 0 "TLE 0.0 days old" dop --orbits ${os_tle} --lla 49.1442,12.8789,666
  --start 2010-07-01T12:00:00Z --end 2010-07-01T13:00:00Z)
if(EXISTS ${os_nav})
  gnssray_cli_test(sats_nav 0 "orbits: RINEX navigation file brdc1820.10n \\(broadcast\\)"
    sats --orbits ${os_nav} ${os_at} --lla 49.1442,12.8789,666)
  gnssray_cli_test(dop_nav 0 "orbits: RINEX navigation file brdc1820.10n \\(broadcast\\)" dop --orbits ${os_nav}
    --lla 49.1442,12.8789,666 --start 2010-07-01T12:00:00Z --end 2010-07-01T13:00:00Z)
endif()

# The map commands over the synthetic wall (the orbits' epoch is 2010; the wall is anywhere in time).
set(os_map_cases)
foreach(kind IN ITEMS yuma tle nav)
  set(src ${os_${kind}})
  if(kind STREQUAL "nav" AND NOT EXISTS ${os_nav})
    continue()
  endif()
  set(label "almanac 0.0 days old")
  if(kind STREQUAL "tle")
    set(label "TLE 0.0 days old")
  elseif(kind STREQUAL "nav")
    set(label "broadcast")
  endif()
  gnssray_cli_test(rays_${kind} 0 "orbits: .*\\(${label}\\)" rays ${os_wall} --orbits ${src} ${os_at})
  gnssray_cli_test(skyplot_${kind} 0 "wrote .*sky_${kind}.svg" skyplot ${os_wall} --orbits ${src} ${os_at}
    -o ${os_dir}/sky_${kind}.svg)
  gnssray_cli_test(dop_distribution_${kind} 0 "orbits: .*\\(${label}\\)" dop-distribution ${os_wall}
    --orbits ${src} ${os_at})
  gnssray_cli_test(visibility_map_${kind} 0 "orbits: .*\\(${label}\\)" visibility-map --map ${os_synth}/wall.gvx
    --orbits ${src} ${os_at} --cell 4 -o ${os_dir}/vis_${kind} --quiet)
  gnssray_cli_test(forecast_${kind} 0 "orbits: .*\\(${label}\\)" forecast --map ${os_synth}/wall.gvx
    --orbits ${src} --grid 37.08605,-76.37995,37.08620,-76.37980,10 --agl --start 2010-07-01T12:00:00Z
    --end 2010-07-01T13:00:00Z --step 30min -o ${os_dir}/fc_${kind} --quiet)
  list(APPEND os_map_cases cli_rays_${kind} cli_skyplot_${kind} cli_dop_distribution_${kind} cli_visibility_map_${kind}
    cli_forecast_${kind})
  # validate and calibrate with observations of the same day (tests/data/orbits/README.md).
  gnssray_cli_test(validate_${kind} 0 "orbits: .*\\(${label}\\)" validate --rinex ${os_data}/wettzell_1820.10o
    --orbits ${src} -o ${os_dir}/val_${kind})
  gnssray_cli_test(calibrate_${kind} 0 "orbits: .*\\(${label}\\)" calibrate --rinex ${os_data}/wettzell_1820.10o
    --orbits ${src} -o ${os_dir}/cal_${kind}.json)
endforeach()
set_tests_properties(${os_map_cases} PROPERTIES FIXTURES_REQUIRED synth_wall_gvx)

# Done-when: a forecast 7 days after the almanac's time of applicability runs and says how old its
# almanac is (6.9 to 7.0 days over the window: not yet beyond the 7 days an almanac is good for).
gnssray_cli_test(forecast_yuma_week_later 0 "orbits: YUMA almanac brdc1820_noon.yuma \\(almanac 6.9 to 7.0 days old\\)\n"
  forecast --orbits ${os_yuma} --grid 37,-76,37.001,-75.999,50 --ellipsoidal --start 2010-07-08T10:00:00Z
  --end 2010-07-08T11:00:00Z -o ${os_dir}/fc_week --quiet)
gnssray_cli_test(forecast_yuma_stale 0 "almanac 9.0 days old, beyond the 7 days it is good for.*APPROXIMATE"
  forecast --orbits ${os_yuma} --grid 37,-76,37.001,-75.999,50 --ellipsoidal --start 2010-07-10T12:00:00Z
  --end 2010-07-10T12:00:00Z -o ${os_dir}/fc_stale --quiet)

# availability over the Zurich city model (shared data) with broadcast orbits.
if(EXISTS ${GNSSRAY_SHARED}/mesh/zurich_subset_lod2.json AND EXISTS ${os_nav})
  gnssray_cli_test(availability_nav 0 "orbits: RINEX navigation file brdc1820.10n \\(broadcast\\)"
    availability --mesh ${GNSSRAY_SHARED}/mesh/zurich_subset_lod2.json --orbits ${os_nav}
    --start 2010-07-01T12:00:00Z --bbox 47.3809,8.5333,47.3819,8.5348 --grid 3x3 --duration 30min -o ${os_dir}/avail
    --quiet)
endif()

# Compressed sources: gzip is told by its magic bytes, then the kind by the content.
file(ARCHIVE_CREATE OUTPUT ${os_dir}/almanac.gz PATHS ${os_yuma} FORMAT raw COMPRESSION GZip)
gnssray_cli_test(orbits_info_yuma_gzip 0 "format         YUMA almanac.*satellites     28" orbits-info ${os_dir}/almanac.gz
  --at 2010-07-01T00:00:00Z)
