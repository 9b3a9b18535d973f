# The daemon's wiring. bc_dds: the DDS entities and QoS of one train
# (dds.h, docs/dds.md), shared with the tools (bcurve watch) and the tests.
# lib/ddsio/dds_security.c: the DDS Security documents and Cyclone's plugins
# (docs/security.md), shared by the daemon, the tools and the tests.
add_library(bc_dds STATIC dds.c ${PROJECT_SOURCE_DIR}/lib/ddsio/dds_security.c)
target_include_directories(bc_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib/ddsio)
# Debian installs Cyclone DDS's security plugins beside libddsc, in a folder
# of their own that the loader does not search: the default plugin folder.
find_path(BC_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
        /usr/local/lib /usr/lib
  NO_DEFAULT_PATH)
if(BC_DDS_SECURITY_PLUGIN_DIR)
  target_compile_definitions(bc_dds PRIVATE BC_DDS_SECURITY_PLUGIN_DIR="${BC_DDS_SECURITY_PLUGIN_DIR}")
else()
  message(WARNING "Cyclone DDS security plugins not found: DDS Security needs dds.security.plugin_dir")
endif()
# lib/ headers only: dds.c checks that the IDL enums mirror the library's.
target_include_directories(bc_dds PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(bc_dds PUBLIC bc_idl_types)

# The daemon.
add_executable(brakecurved main.c loop.c inputs.c record.c publish.c dds_inputs.c
  train_data.c)
target_link_libraries(brakecurved PRIVATE bc_dds bc_io bc_etcs bc_platform bc_physics)
target_compile_definitions(brakecurved PRIVATE BC_VERSION="${PROJECT_VERSION}")
install(TARGETS brakecurved RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
