# Finds every third-party dependency and wraps each in a namespaced target `Dep::name`, so the
# rest of the build, and the installed gnssrayConfig.cmake, see one spelling per dependency.
# Each dependency has a file of its own in this folder; the installed config includes the same
# files, so a consumer of the static library resolves the same targets.
include(${CMAKE_CURRENT_LIST_DIR}/eigen.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/geographiclib.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/zlib.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/tbb.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/proj.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/octomap.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/embree.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/pcl.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/cairo.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/laz.cmake) # only when GNSSRAY_WITH_LAZ
