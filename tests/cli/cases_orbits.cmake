# gnssray orbits-info: coverage of real SP3 files, merging, nominal constellations, bad input.
set(orbits_dir ${GNSSRAY_SHARED}/orbits)
if(EXISTS ${orbits_dir}/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3)
  gnssray_cli_test(orbits_info_file 0
    "coverage UTC   2019-04-11T23:59:42Z to 2019-04-12T23:44:42Z.*coverage GPST  2019-04-12T00:00:00 GPST to 2019-04-12T23:45:00 GPST.*interval       900 s.*satellites     108 \\(GPS 30, GLONASS 22, Galileo 22, BeiDou 30, QZSS 4\\)"
    orbits-info ${orbits_dir}/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3)
  gnssray_cli_test(orbits_info_merged 0
    "merged: 2 SP3 files.*coverage UTC   2019-04-10T23:59:42Z to 2019-04-12T23:44:42Z"
    orbits-info ${orbits_dir}/WUM0MGXFIN_20191010000_01D_15M_ORB.SP3 ${orbits_dir}/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3)
  gnssray_cli_test(orbits_info_json 0
    "\"coverage\": \\{\n +\"first_utc\": \"2019-04-11T23:59:42Z\",\n +\"last_utc\": \"2019-04-12T23:44:42Z\""
    orbits-info --format json ${orbits_dir}/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3)
endif()
if(EXISTS ${orbits_dir}/COD0MGXFIN_20230500000_01D_05M_ORB.SP3.gz)
  gnssray_cli_test(orbits_info_gzip 0 "SP3-d.*interval       300 s.*epochs         289"
    orbits-info ${orbits_dir}/COD0MGXFIN_20230500000_01D_05M_ORB.SP3.gz)
endif()
if(EXISTS ${orbits_dir}/edge_cases/issue1327-136-sats.sp3)
  gnssray_cli_test(orbits_info_skipped 0 "skipped        68 records \\(LEO 68\\)"
    orbits-info ${orbits_dir}/edge_cases/issue1327-136-sats.sp3)
endif()
gnssray_cli_test(orbits_info_nominal 0 "nominal GPS\\+Galileo constellations \\(approximate\\).*satellites     48"
  orbits-info nominal:GE)
gnssray_cli_test(orbits_info_missing_file 1 "orbits-info: .*no-such-file.sp3: cannot open"
  orbits-info ${CMAKE_CURRENT_BINARY_DIR}/no-such-file.sp3)
gnssray_cli_test(orbits_info_directory 1 "is a directory, expected a file" orbits-info ${CMAKE_CURRENT_SOURCE_DIR})
gnssray_cli_test(orbits_info_no_args 2 "expected at least one SP3 file or nominal" orbits-info)
gnssray_cli_test(orbits_info_bad_format 2 "--format: expected table or json" orbits-info --format xml nominal)
gnssray_cli_test(orbits_info_bad_nominal 2 "unknown system 'X'" orbits-info nominal:GX)
