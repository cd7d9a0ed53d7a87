# gnssray skyplot: the three formats from the wall scene's map (cases_raycast.cmake makes it),
# then the files checked by their own readers (XML parser, PNG chunks and CRCs, PDF structure).
set(skyplot_dir ${CMAKE_CURRENT_BINARY_DIR}/skyplot)
file(MAKE_DIRECTORY ${skyplot_dir})
set_tests_properties(cli_synth_then_voxelize PROPERTIES FIXTURES_SETUP synth_wall_gvx)
foreach(ext svg png pdf)
  gnssray_cli_test(skyplot_${ext} 0 "wrote .*sky.${ext}: [0-9]+ satellites above the mask" skyplot
    --map ${synth_dir}/wall.gvx --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1 --size 500
    -o ${skyplot_dir}/sky.${ext})
  set_tests_properties(cli_skyplot_${ext} PROPERTIES FIXTURES_REQUIRED synth_wall_gvx FIXTURES_SETUP skyplot_files)
endforeach()
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME cli_skyplot_files_parse COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_skyplot.py
    ${skyplot_dir}/sky.svg ${skyplot_dir}/sky.png ${skyplot_dir}/sky.pdf 500)
  set_tests_properties(cli_skyplot_files_parse PROPERTIES FIXTURES_REQUIRED skyplot_files LABELS "cli")
endif()
gnssray_cli_test(skyplot_bad_size 2 "--size: expected an integer from 200 to 8000, got .100." skyplot
  --map ${synth_dir}/wall.gvx --orbits nominal --at 2026-01-01T00:00:00Z --lla 37.0861,-76.3799,1 --size 100
  -o ${skyplot_dir}/never.png)
set_tests_properties(cli_skyplot_bad_size PROPERTIES FIXTURES_REQUIRED synth_wall_gvx)
