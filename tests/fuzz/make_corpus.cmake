# Writes the fuzz_sp3 seed corpus: SRC (the shared orbits folder) -> DST. Run with cmake -P.
# The plain SP3 files and the edge cases are copied whole into the build tree; run the fuzzer
# with -max_len=24000 so that it mutates their headers and first epochs rather than 600 kB inputs.
file(MAKE_DIRECTORY ${DST})
if(NOT EXISTS ${SRC})
  message(STATUS "no shared orbit data at ${SRC}: empty seed corpus")
  return()
endif()
file(GLOB seeds ${SRC}/*.sp3 ${SRC}/*.SP3 ${SRC}/edge_cases/*)
foreach(f IN LISTS seeds)
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${DST}/${name} COPYONLY)
endforeach()
