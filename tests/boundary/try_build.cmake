# cmake -DBUILD_DIR=... -DTARGET=... -DEXPECT=success|failure [-DMISSING=header] -P try_build.cmake
# Builds one target of the configured build tree. With EXPECT=failure it passes only when the
# build fails because MISSING was not found (so an unrelated failure does not count).
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(EXPECT STREQUAL "success")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${TARGET} should build but failed:\n${out}")
  endif()
  message(STATUS "${TARGET} built, as expected")
elseif(EXPECT STREQUAL "failure")
  if(rc EQUAL 0)
    message(FATAL_ERROR "${TARGET} built, but its include of ${MISSING} crosses the module graph and must fail")
  endif()
  string(REGEX MATCH "${MISSING}[^\n]*(No such file or directory|file not found)" why "${out}")
  if(NOT why)
    message(FATAL_ERROR "${TARGET} failed, but not because ${MISSING} was not found:\n${out}")
  endif()
  message(STATUS "${TARGET} failed as expected: ${why}")
else()
  message(FATAL_ERROR "EXPECT must be success or failure, got '${EXPECT}'")
endif()
