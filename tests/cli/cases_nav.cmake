# gnssray sats / dop: exit codes and messages.
set(WUM ${GNSSRAY_SHARED}/orbits/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3)
if(EXISTS ${WUM})
  gnssray_cli_test(sats_csv 0 "sat,x_m,y_m,z_m,az_deg,el_deg,range_m.(G|R|E|C|J)[0-9][0-9],"
    sats --orbits ${WUM} --at 2019-04-12T00:40:00Z --lla -45.8776,170.5001,16 --format csv)
  gnssray_cli_test(sats_outside_coverage 1 "outside the orbit coverage 2019-04-1"
    sats --orbits ${WUM} --at 2019-04-14T00:00:00Z --lla -45.8776,170.5001,16)
  gnssray_cli_test(dop_csv 0 "time,n_sats,gdop,pdop,hdop,vdop,tdop.2019-04-12T01:00:00Z,[0-9]+,[0-9]"
    dop --orbits ${WUM} --lla -45.8776,170.5001,16 --start 2019-04-12T01:00:00Z --end 2019-04-12T02:00:00Z
    --step 30min --format csv)
  gnssray_cli_test(dop_single_system_unavailable 0 "NaN"
    dop --orbits ${WUM} --lla -45.8776,170.5001,16 --start 2019-04-12T01:00:00Z --end 2019-04-12T01:00:00Z
    --systems J --mask 30 --format csv)
endif()
gnssray_cli_test(sats_nominal 0 "APPROXIMATE" sats --orbits nominal --at 2026-12-12T00:00:00Z --lla 37.1,-76.4,0)
gnssray_cli_test(sats_bad_time 2 "invalid time '2019-13-01'" sats --orbits nominal --at 2019-13-01 --lla 0,0,0)
gnssray_cli_test(sats_bad_lla 2 "--lla: expected" sats --orbits nominal --at 2019-04-12T00:00:00Z --lla 0,0)
gnssray_cli_test(sats_bad_system 2 "unknown GNSS system letter 'X'"
  sats --orbits nominal --at 2019-04-12T00:00:00Z --lla 0,0,0 --systems GX)
gnssray_cli_test(sats_missing_file 1 "no_such_file.sp3"
  sats --orbits no_such_file.sp3 --at 2019-04-12T00:00:00Z --lla 0,0,0)
gnssray_cli_test(sats_missing_option 2 "missing required option --at" sats --orbits nominal --lla 0,0,0)
gnssray_cli_test(dop_bad_step 2 "--step: expected a duration above 0 and at most 86400 s, such as 30s, 10min or 2h, got .fast." dop --orbits nominal --lla 0,0,0 --start 2026-01-01T00:00:00Z
  --end 2026-01-01T01:00:00Z --step fast)
gnssray_cli_test(sats_help 0 "usage: gnssray sats" sats --help)
