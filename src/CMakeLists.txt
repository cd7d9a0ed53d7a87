# One OBJECT library gnssray_<module> per module declared in src/modules.cmake, combined into the
# one static library gnssray (libgnssray.a, gnssray::gnssray) that is installed and that the
# command, tests and benchmarks link. New .cpp files in a module folder are picked up by the glob.
#
# The boundary check: a module compiles against include trees made for it in the build folder,
#   module_include/<module>/public/gnssray/<module>  -> include/gnssray/<module>  (symlink)
#   module_include/<module>/private/<module>         -> src/<module>              (symlink)
# gnssray_<module> puts its public tree on its PUBLIC include path and its private tree on its
# PRIVATE one, and links the OBJECT libraries of the modules it names, so it sees exactly its
# own headers and those of the modules below it. An #include of any other module's header is
# "No such file or directory" at compile time: the build fails.
get_property(GNSSRAY_MODULES GLOBAL PROPERTY GNSSRAY_MODULES)
set(GNSSRAY_MODULE_TREES ${CMAKE_CURRENT_BINARY_DIR}/module_include)
set_property(GLOBAL PROPERTY GNSSRAY_MODULE_TREES ${GNSSRAY_MODULE_TREES})

function(gnssray_link_tree link target)
  get_filename_component(parent ${link} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(REMOVE ${link})
  file(CREATE_LINK ${target} ${link} SYMBOLIC)
endfunction()

# gnssray_compile_as_module(target module): compiles target's sources as if they were in
# module (the same include trees, lower modules and private dependencies); used by each module
# and by the boundary test (tests/boundary).
function(gnssray_compile_as_module target module)
  get_property(trees GLOBAL PROPERTY GNSSRAY_MODULE_TREES)
  get_property(lower GLOBAL PROPERTY GNSSRAY_MODULE_${module}_MODULES)
  get_property(public GLOBAL PROPERTY GNSSRAY_MODULE_${module}_PUBLIC)
  get_property(link GLOBAL PROPERTY GNSSRAY_MODULE_${module}_LINK)
  get_property(compile GLOBAL PROPERTY GNSSRAY_MODULE_${module}_COMPILE)
  list(TRANSFORM lower PREPEND gnssray_)
  list(TRANSFORM public PREPEND Dep::)
  list(TRANSFORM link PREPEND Dep::)
  list(TRANSFORM compile PREPEND Dep::)
  if(NOT target STREQUAL gnssray_${module})
    list(PREPEND lower gnssray_${module})
  endif()
  target_include_directories(${target} PRIVATE ${trees}/${module}/private)
  target_link_libraries(${target} PUBLIC ${lower} ${public} PRIVATE ${link} ${compile})
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE ${GNSSRAY_WARNINGS} ${GNSSRAY_FUZZ_COVERAGE})
endfunction()

add_library(gnssray STATIC)
add_library(gnssray::gnssray ALIAS gnssray)
foreach(module IN LISTS GNSSRAY_MODULES)
  gnssray_link_tree(${GNSSRAY_MODULE_TREES}/${module}/public/gnssray/${module} ${PROJECT_SOURCE_DIR}/include/gnssray/${module})
  gnssray_link_tree(${GNSSRAY_MODULE_TREES}/${module}/private/${module} ${CMAKE_CURRENT_SOURCE_DIR}/${module})
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  add_library(gnssray_${module} OBJECT ${module_sources})
  target_include_directories(gnssray_${module} PUBLIC ${GNSSRAY_MODULE_TREES}/${module}/public)
  gnssray_compile_as_module(gnssray_${module} ${module})
  target_sources(gnssray PRIVATE $<TARGET_OBJECTS:gnssray_${module}>)
endforeach()

# Internal headers: a few private headers of a module that the modules above it may include
# too (never installed, so third-party types may appear in them). Each is linked into
# module_include/<module>/internal/<module>/ and reached as "<module>/<file>"; every other
# private header stays private.
set(GNSSRAY_INTERNAL_HEADERS core/json.hpp core/le_bytes.hpp)
foreach(header IN LISTS GNSSRAY_INTERNAL_HEADERS)
  string(REGEX MATCH "^[^/]+" module ${header})
  gnssray_link_tree(${GNSSRAY_MODULE_TREES}/${module}/internal/${header} ${CMAKE_CURRENT_SOURCE_DIR}/${header})
  target_include_directories(gnssray_${module} PUBLIC ${GNSSRAY_MODULE_TREES}/${module}/internal)
endforeach()

# The combined library: its users (the command, tests, benchmarks, installed consumers) see every
# public header, and link what the modules link; header-only private dependencies stay out.
gnssray_module_dependencies(GNSSRAY_PUBLIC_DEPENDENCIES PUBLIC)
gnssray_module_dependencies(GNSSRAY_LINK_DEPENDENCIES LINK)
list(TRANSFORM GNSSRAY_PUBLIC_DEPENDENCIES PREPEND Dep:: OUTPUT_VARIABLE public_targets)
list(TRANSFORM GNSSRAY_LINK_DEPENDENCIES PREPEND Dep:: OUTPUT_VARIABLE link_targets)
target_compile_features(gnssray PUBLIC cxx_std_20)
target_include_directories(gnssray
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gnssray PUBLIC ${public_targets} PRIVATE ${link_targets})
set_target_properties(gnssray PROPERTIES EXPORT_NAME gnssray)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/gnssray_version.h.in ${CMAKE_CURRENT_BINARY_DIR}/gnssray_version.h @ONLY)
target_include_directories(gnssray_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

# The forecast viewer page is kept as a plain HTML file and embedded as a string at build time.
set(GNSSRAY_VIEWER_HTML ${CMAKE_CURRENT_SOURCE_DIR}/forecast/viewer.html)
set(GNSSRAY_VIEWER_CPP ${CMAKE_CURRENT_BINARY_DIR}/viewer_html.cpp)
# three.js (third_party/three, MIT) is inlined into it for the page's 3-D view.
set(GNSSRAY_THREE_JS ${PROJECT_SOURCE_DIR}/third_party/three/three.module.min.js)
add_custom_command(OUTPUT ${GNSSRAY_VIEWER_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${GNSSRAY_VIEWER_HTML} -DTHREE=${GNSSRAY_THREE_JS} -DOUT=${GNSSRAY_VIEWER_CPP}
    -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${GNSSRAY_VIEWER_HTML} ${GNSSRAY_THREE_JS} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the forecast viewer page")
target_sources(gnssray_forecast PRIVATE ${GNSSRAY_VIEWER_CPP})
