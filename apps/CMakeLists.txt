# The gnssray command: a thin front end over the library. Each subcommand is apps/cmd_*.cpp,
# registering itself; the subcommands and their shared option groups form one object library so
# that the tests can link them into a second command with a signal model of their own
# (tests/support/foliage_depth_model.cpp) without compiling them again.
file(GLOB GNSSRAY_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM GNSSRAY_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# The help texts are prose in help/NAME.txt, one file a command, compiled in as one generated file.
file(GLOB GNSSRAY_HELP_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/help/*.txt)
set(GNSSRAY_HELP_NAMES "")
foreach(f IN LISTS GNSSRAY_HELP_FILES)
  get_filename_component(name "${f}" NAME_WE)
  string(APPEND GNSSRAY_HELP_NAMES "${name},")
endforeach()
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/help_texts.cpp
  COMMAND ${CMAKE_COMMAND} -DHELP_DIR=${CMAKE_CURRENT_SOURCE_DIR}/help -DOUT=${CMAKE_CURRENT_BINARY_DIR}/help_texts.cpp
          -DHELP_NAMES=${GNSSRAY_HELP_NAMES} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_help.cmake
  DEPENDS ${GNSSRAY_HELP_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_help.cmake
  COMMENT "Embedding the commands' help texts")
add_library(gnssray_commands OBJECT ${GNSSRAY_APP_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/help_texts.cpp)
target_compile_options(gnssray_commands PRIVATE ${GNSSRAY_WARNINGS})
target_link_libraries(gnssray_commands PUBLIC gnssray::gnssray)
add_executable(gnssray_cli main.cpp $<TARGET_OBJECTS:gnssray_commands>)
set_target_properties(gnssray_cli PROPERTIES OUTPUT_NAME gnssray RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_options(gnssray_cli PRIVATE ${GNSSRAY_WARNINGS})
target_link_libraries(gnssray_cli PRIVATE gnssray::gnssray)
install(TARGETS gnssray_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
