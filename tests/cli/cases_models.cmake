# The command built with a signal model of the tests' own (gnssray_with_test_model: the command's
# objects plus tests/support/foliage_depth_model.cpp): its help lists the model, and every
# command that takes --model runs it, with no change to the command.
if(TARGET gnssray_with_test_model)
  function(gnssray_test_model_cli name exit_code regex)
    add_test(NAME cli_${name}
      COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:gnssray_with_test_model> -DEXPECT=${exit_code} -DREGEX=${regex}
        "-DARGS=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake)
    set_tests_properties(cli_${name} PROPERTIES LABELS "cli" FIXTURES_REQUIRED "synth_wall_las;synth_wall_gvx")
  endfunction()
  set(model_dir ${CMAKE_CURRENT_BINARY_DIR}/test_model)
  set(wall_map ${CMAKE_CURRENT_BINARY_DIR}/synth/wall.gvx) # cases_raycast.cmake's fixture
  gnssray_test_model_cli(test_model_listed 0 "skymap, path-class, foliage-depth \\(default voxel-sum" forecast --help)
  gnssray_test_model_cli(test_model_rays 0 "model: foliage-depth:max=2\n[0-9]+ satellites above the mask"
    rays --map ${wall_map} --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1.5
    --model foliage-depth)
  gnssray_test_model_cli(test_model_forecast_grid 0 "wrote .*forecast.csv"
    forecast --map ${wall_map} --orbits nominal:GR --grid 37.08595,-76.38005,37.08625,-76.37975,5
    --altitudes 1.5 --ellipsoidal --start 2026-01-01T00:00:00Z --end 2026-01-01T01:00:00Z --model foliage-depth:max=1
    --quiet -o ${model_dir}/forecast)
  gnssray_test_model_cli(test_model_bad_parameter 2 "signal model foliage-depth: unknown parameter 'depth' \\(expected one of: max\\)"
    rays --map ${wall_map} --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1.5
    --model foliage-depth:depth=3)
endif()
