# Numeric option validation: every bad value is a usage error (exit 2) naming the option and the
# accepted range, reported before any input file is opened (so none of these needs real data).
set(fc_args forecast --orbits nominal --grid 37,-76,37.001,-75.999,50 --ellipsoidal
  --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z -o ${CMAKE_CURRENT_BINARY_DIR}/fc_never)
set(sats_args sats --orbits nominal --at 2026-01-01T00:00:00Z --lla 37,-76,0)
set(dop_args dop --orbits nominal --lla 37,-76,0 --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z)
set(rays_args --map ${CMAKE_CURRENT_BINARY_DIR}/no_map.gvx --orbits nominal --at 2026-01-01T00:00:00Z --lla 37,-76,0)
set(never ${CMAKE_CURRENT_BINARY_DIR}/never)
set(threads_range "--threads: expected an integer from 1 to 1024, got")

# --threads: the same group and the same check in forecast and voxelize.
gnssray_cli_test(forecast_threads_negative 2 "${threads_range} '-1'" ${fc_args} --threads -1)
gnssray_cli_test(forecast_threads_zero 2 "${threads_range} '0'" ${fc_args} --threads 0)
gnssray_cli_test(forecast_threads_huge 2 "${threads_range} '100000'" ${fc_args} --threads 100000)
gnssray_cli_test(forecast_threads_not_a_number 2 "${threads_range} 'many'" ${fc_args} --threads many)
gnssray_cli_test(forecast_threads_fraction 2 "${threads_range} '1.5'" ${fc_args} --threads 1.5)
gnssray_cli_test(voxelize_threads_zero 2 "${threads_range} '0'" voxelize in.las -o ${never}.gvx --threads 0)
gnssray_cli_test(voxelize_threads_huge 2 "${threads_range} '100000'" voxelize in.las -o ${never}.gvx --threads=100000)
# A valid count passes (the open-sky forecast needs no data files).
gnssray_cli_test(forecast_threads_one 0 "estimates in" ${fc_args} --threads 1 --quiet)

# --mask: -10 to 90 degrees in every command of the sky group; NaN and infinities refused.
set(mask_range "--mask: expected a number from -10 to 90 degrees, got")
gnssray_cli_test(forecast_mask_95 2 "${mask_range} '95'" ${fc_args} --mask 95)
gnssray_cli_test(sats_mask_95 2 "${mask_range} '95'" ${sats_args} --mask 95)
gnssray_cli_test(sats_mask_below_range 2 "${mask_range} '-11'" ${sats_args} --mask -11)
gnssray_cli_test(dop_mask_nan 2 "${mask_range} 'nan'" ${dop_args} --mask nan)
gnssray_cli_test(rays_mask_inf 2 "${mask_range} 'inf'" rays ${rays_args} --mask inf)
gnssray_cli_test(skyplot_mask_text 2 "${mask_range} 'high'" skyplot ${rays_args} --mask high -o ${never}.svg)
# The ends of the range are accepted: -10 (a receiver high above the terrain) and 90.
gnssray_cli_test(sats_mask_minus_10 0 "APPROXIMATE" ${sats_args} --mask -10)
gnssray_cli_test(sats_mask_90 0 "APPROXIMATE" ${sats_args} --mask 90)

# --step: a positive duration of at most a day.
set(step_range "--step: expected a duration above 0 and at most 86400 s")
gnssray_cli_test(forecast_step_zero 2 "${step_range}.*got '0s'" ${fc_args} --step 0s)
gnssray_cli_test(dop_step_zero 2 "${step_range}.*got '0s'" ${dop_args} --step 0s)
gnssray_cli_test(dop_step_negative 2 "${step_range}.*got '-5min'" ${dop_args} --step -5min)
gnssray_cli_test(dop_step_two_days 2 "${step_range}.*got '2d'" ${dop_args} --step 2d)

# --lla: finite latitude, longitude and height within range.
set(lla_range "--lla: expected LAT,LON,H with LAT from -90 to 90")
gnssray_cli_test(sats_lla_nan_height 2 "${lla_range}.*got '37,-76,nan'" sats --orbits nominal
  --at 2026-01-01T00:00:00Z --lla 37,-76,nan)
gnssray_cli_test(dop_lla_latitude_95 2 "${lla_range}.*got '95,0,0'" dop --orbits nominal --lla 95,0,0
  --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z)
gnssray_cli_test(rays_lla_height_inf 2 "${lla_range}.*got '37,-76,inf'" rays --map x.gvx --orbits nominal
  --at 2026-01-01T00:00:00Z --lla 37,-76,inf)

# forecast's own numbers.
gnssray_cli_test(forecast_densify_zero 2 "--densify: expected a number above 0 and at most 100000 m, got '0'"
  ${fc_args} --densify 0)
gnssray_cli_test(forecast_min_usable_zero 2 "--min-usable: expected an integer from 1 to 100, got '0'"
  ${fc_args} --min-usable 0)
gnssray_cli_test(forecast_hdop_max_nan 2 "--hdop-max: expected a number above 0 and at most 1000, got 'nan'"
  ${fc_args} --hdop-max nan)
gnssray_cli_test(forecast_altitudes_inf 2 "--altitudes: expected heights from -1000 to 100000 m" ${fc_args}
  --altitudes 0,inf)

# voxelize's sizes.
gnssray_cli_test(voxelize_voxel_not_a_number 2 "--voxel: expected a number from 0.05 to 10 m, got 'half'"
  voxelize in.las -o ${never}.gvx --voxel half)
gnssray_cli_test(voxelize_terrain_res_nan 2 "--terrain-res: expected a number from 0.1 to 100 m, got 'nan'"
  voxelize in.las -o ${never}.gvx --terrain-res nan)
gnssray_cli_test(voxelize_terrain_res_small 2 "--terrain-res: expected a number from 0.1 to 100 m, got '0.01'"
  voxelize in.las -o ${never}.gvx --terrain-res 0.01)

# skyplot --size, checked before the map is opened.
gnssray_cli_test(skyplot_size_small 2 "--size: expected an integer from 200 to 8000, got '100'"
  skyplot ${rays_args} --size 100 -o ${never}.png)

# synth: general options by range; scene parameters must be finite (the library checks the rest).
gnssray_cli_test(synth_seed_negative 2 "--seed: expected an integer from 0 to 4294967295, got '-3'"
  synth wall --seed -3 -o ${never}.las)
gnssray_cli_test(synth_spacing_zero 2 "--spacing: expected a number above 0 and at most 10 m, got '0'"
  synth wall --spacing 0 -o ${never}.las)
gnssray_cli_test(synth_voxels_large 2 "--voxels: expected a number from 0.05 to 10 m, got '50'"
  synth wall --voxels 50 -o ${never}.las)
gnssray_cli_test(synth_parameter_inf 2 "--height: expected a number, got 'inf'" synth wall --height inf -o ${never}.las)

# Help states ranges and units, and the top-level help the exit codes.
gnssray_cli_test(help_exit_codes 0 "exit codes: 0 success, 1 input or processing error.*2 usage error" help)
gnssray_cli_test(forecast_help_ranges 0
  "--mask DEG +elevation mask, degrees above the local horizontal.*--threads N +worker threads, 1 to 1024"
  forecast --help)
gnssray_cli_test(dop_help_window 0 "--step DURATION +epoch spacing, above 0 s and at most 1 d" help dop)
