# Fails when code outside the signal models' own files (src/reception/*_model.cpp) casts to a
# concrete model type: such code asks SignalModel's capabilities instead (docs/architecture.md),
# so that a new model gets every sweep, command and binding. Run with -DROOT=<source dir>.
file(GLOB_RECURSE sources ${ROOT}/src/*.cpp ${ROOT}/src/*.hpp ${ROOT}/apps/*.cpp ${ROOT}/apps/*.hpp
  ${ROOT}/python/src/*.cpp ${ROOT}/include/*.hpp)
set(found "")
foreach(f IN LISTS sources)
  if(f MATCHES "/src/reception/[a-z0-9_]*_model\\.cpp$")
    continue()
  endif()
  file(STRINGS ${f} lines REGEX "_cast<[^>]*(VoxelSumModel|ItuP833Model|BinaryModel|ProbabilisticModel|SkyMapModel)")
  foreach(l IN LISTS lines)
    string(APPEND found "${f}: ${l}\n")
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "casts to concrete signal models outside their files:\n${found}")
endif()
message(STATUS "no casts to concrete signal models outside src/reception/*_model.cpp")
