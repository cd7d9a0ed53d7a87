# The module graph and its third-party dependencies, declared once (src/modules.cmake calls
# gnssray_module for every module) and read by src/CMakeLists.txt (one target per module),
# cmake/gnssray_install.cmake (what the installed package must find) and bench/ (peers).
#
# Each third-party dependency has a wrapper cmake/<name>.cmake that finds it and defines the
# target Dep::<name>. A wrapper may define nothing when an option switches its dependency off
# (laz.cmake with GNSSRAY_WITH_LAZ=OFF); modules that name it then build without it.
include_guard(GLOBAL)

set(GNSSRAY_CMAKE_DIR ${CMAKE_CURRENT_LIST_DIR})

# gnssray_use_dependency(name...): includes cmake/<name>.cmake for each name. Called at the top
# level so that the imported targets are seen by every directory.
function(gnssray_use_dependency)
  foreach(dep IN LISTS ARGN)
    if(NOT EXISTS ${GNSSRAY_CMAKE_DIR}/${dep}.cmake)
      message(FATAL_ERROR "dependency '${dep}': no wrapper ${GNSSRAY_CMAKE_DIR}/${dep}.cmake defining Dep::${dep}")
    endif()
    include(${GNSSRAY_CMAKE_DIR}/${dep}.cmake)
  endforeach()
endfunction()

# gnssray_module(name [MODULES lower...] [PUBLIC dep...] [LINK dep...] [COMPILE dep...])
#   MODULES  modules whose headers this one includes; each must be declared before, so the
#            graph has no cycle. Their own lower modules come along.
#   PUBLIC   third-party libraries whose headers the module's public headers include (Eigen).
#   LINK     private compiled libraries: the installed static library needs them at link time,
#            so the installed package finds them (find_dependency).
#   COMPILE  private header-only libraries: used while compiling the module only, never seen by
#            the installed package.
# Adding a dependency is one word in the module's line (after writing cmake/<name>.cmake).
function(gnssray_module name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "MODULES;PUBLIC;LINK;COMPILE")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "gnssray_module(${name}): unexpected '${arg_UNPARSED_ARGUMENTS}'")
  endif()
  get_property(declared GLOBAL PROPERTY GNSSRAY_MODULES)
  if(name IN_LIST declared)
    message(FATAL_ERROR "gnssray_module(${name}): declared twice")
  endif()
  foreach(lower IN LISTS arg_MODULES)
    if(NOT lower IN_LIST declared)
      message(FATAL_ERROR "gnssray_module(${name}): module '${lower}' must be declared before it")
    endif()
  endforeach()
  foreach(kind PUBLIC LINK COMPILE)
    set(present)
    foreach(dep IN LISTS arg_${kind})
      gnssray_use_dependency(${dep})
      if(TARGET Dep::${dep})
        list(APPEND present ${dep})
      endif()
    endforeach()
    set_property(GLOBAL PROPERTY GNSSRAY_MODULE_${name}_${kind} ${present})
  endforeach()
  set_property(GLOBAL PROPERTY GNSSRAY_MODULE_${name}_MODULES ${arg_MODULES})
  set_property(GLOBAL APPEND PROPERTY GNSSRAY_MODULES ${name})
endfunction()

# gnssray_module_dependencies(out kind...): the union over every module of the dependencies of
# the given kinds (PUBLIC, LINK, COMPILE), in declaration order.
function(gnssray_module_dependencies out)
  get_property(modules GLOBAL PROPERTY GNSSRAY_MODULES)
  set(result)
  foreach(module IN LISTS modules)
    foreach(kind IN LISTS ARGN)
      get_property(deps GLOBAL PROPERTY GNSSRAY_MODULE_${module}_${kind})
      list(APPEND result ${deps})
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES result)
  set(${out} ${result} PARENT_SCOPE)
endfunction()
