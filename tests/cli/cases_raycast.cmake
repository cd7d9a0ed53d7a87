# gnssray synth: synthetic scenes as LAS files in a local ENU frame, and usage errors (exit 2).
set(synth_dir ${CMAKE_CURRENT_BINARY_DIR}/synth)
file(MAKE_DIRECTORY ${synth_dir})

# A 6 m x 1 m wall 10 m north, 1 m thick: the 0.25 m lattice holds 24 x 4 x 24 = 2304 building points.
gnssray_cli_test(synth_wall 0 "wrote .*wall.las: [0-9]+ points \\(class 2: [0-9]+, class 6: 2304\\) in frame enu:37.0861,-76.3799,0"
  synth wall --height 6 --width 6 --distance 10 --thickness 1 --output ${synth_dir}/wall.las)
set_tests_properties(cli_synth_wall PROPERTIES FIXTURES_SETUP synth_wall_las)
# gnssray voxelize reads the frame from the file's gnssray VLR, without --crs.
gnssray_cli_test(synth_then_voxelize 0 "kept: +building 2304, foliage 0.*voxels: +building [1-9][0-9]*, foliage 0"
  voxelize ${synth_dir}/wall.las -o ${synth_dir}/wall.gvx --quiet)
set_tests_properties(cli_synth_then_voxelize PROPERTIES FIXTURES_REQUIRED synth_wall_las)

gnssray_cli_test(synth_voxels 0 "occupied voxels at 0.500 m: building 0, foliage [1-9][0-9]*"
  synth slab --extent 10 --thickness 2 --no-ground --point-format 3 --voxels 0.5 -o ${synth_dir}/slab.las)
gnssray_cli_test(synth_origin 0 "in frame enu:-45.5,170.25,12"
  synth gantry --height 20 --origin enu:-45.5,170.25,12 --no-ground --spacing 0.5 -o ${synth_dir}/gantry.las)
gnssray_cli_test(synth_help 0 "corridor: a forest with a clearing" synth --help)

gnssray_cli_test(synth_no_kind 2 "expected one scene kind" synth -o ${synth_dir}/never.las)
gnssray_cli_test(synth_unknown_kind 2 "unknown scene kind 'castle' \\(expected one of: wall, canyon" synth castle -o ${synth_dir}/never.las)
gnssray_cli_test(synth_wrong_parameter 2 "--east-height is not a parameter of wall" synth wall --east-height 3 -o ${synth_dir}/never.las)
gnssray_cli_test(synth_bad_number 2 "--height: expected a number, got 'tall'" synth wall --height tall -o ${synth_dir}/never.las)
gnssray_cli_test(synth_bad_value 2 "scene wall: height must be > 0" synth wall --height -2 -o ${synth_dir}/never.las)
gnssray_cli_test(synth_no_output 2 "missing required option --output" synth wall)
gnssray_cli_test(synth_bad_origin 2 "expected an ENU frame 'enu:LAT,LON,H'" synth wall --origin 95,0,0 -o ${synth_dir}/never.las)
gnssray_cli_test(synth_bad_format 2 "--point-format: expected 1 or 3" synth wall --point-format 6 -o ${synth_dir}/never.las)

# gnssray dop-distribution (issue 10): the wall scene (no trees: every satellite certain or lost),
# and the option checks of the probabilistic model.
gnssray_cli_test(dop_distribution_wall 0 "0 uncertain; 1 events enumerated.*P\\(fix\\) +1\\.0000"
  dop-distribution --map ${synth_dir}/wall.gvx --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1.5)
set_tests_properties(cli_synth_then_voxelize PROPERTIES FIXTURES_SETUP synth_wall_gvx)
set_tests_properties(cli_dop_distribution_wall PROPERTIES FIXTURES_REQUIRED "synth_wall_las;synth_wall_gvx")
gnssray_cli_test(dop_distribution_bad_probability 2 "p_thin, p_dense and ratio must lie in \\[0, 1\\]"
  dop-distribution --map no_map.gvx --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1.5
  --model probabilistic:p_thin=1.5)
gnssray_cli_test(dop_distribution_not_probabilistic 2 "needs a model of survival probabilities \\(probabilistic\\)"
  dop-distribution --map no_map.gvx --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1.5 --model binary)
gnssray_cli_test(rays_probabilistic_p_column 0 "status,usable,p\n[A-Z][0-9]+,.*,(0|1)\\.0000"
  rays --map ${synth_dir}/wall.gvx --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1.5
  --model probabilistic --format csv)
set_tests_properties(cli_rays_probabilistic_p_column PROPERTIES FIXTURES_REQUIRED "synth_wall_las;synth_wall_gvx")
