# Command-line behaviour: expected output by regex and exit codes for bad input.
# gnssray_cli_test(NAME EXIT_CODE REGEX args...) runs gnssray with args; the exit code must match
# and, when REGEX is not empty, the output (stdout+stderr) must match it.
set(GNSSRAY_SHARED ${GNSSRAY_SHARED_DATA_DIR})
function(gnssray_cli_test name exit_code regex)
  add_test(NAME cli_${name}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:gnssray_cli> -DEXPECT=${exit_code} -DREGEX=${regex}
      "-DARGS=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake)
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli")
endfunction()

gnssray_cli_test(help 0 "commands:" help)
gnssray_cli_test(no_args 2 "usage:")
gnssray_cli_test(unknown_command 2 "unknown command 'frobnicate'" frobnicate)

file(GLOB cli_case_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/cases_*.cmake)
foreach(f IN LISTS cli_case_files)
  include(${f})
endforeach()
