# The gnssray command: a thin front end over the library. Each subcommand is apps/cmd_*.cpp.
file(GLOB GNSSRAY_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gnssray_cli ${GNSSRAY_APP_SOURCES})
set_target_properties(gnssray_cli PROPERTIES OUTPUT_NAME gnssray RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_options(gnssray_cli PRIVATE ${GNSSRAY_WARNINGS})
target_link_libraries(gnssray_cli PRIVATE gnssray::gnssray)
install(TARGETS gnssray_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
