# The daemon's wiring. bc_dds: the DDS entities and QoS of one train
# (dds.h, docs/dds.md), shared with the tools (bcurve watch) and the tests.
add_library(bc_dds STATIC dds.c)
target_include_directories(bc_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# lib/ headers only: dds.c checks that the IDL enums mirror the library's.
target_include_directories(bc_dds PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(bc_dds PUBLIC bc_idl_types)

# The daemon.
add_executable(brakecurved main.c loop.c inputs.c record.c publish.c dds_inputs.c restart.c
  train_data.c)
target_link_libraries(brakecurved PRIVATE bc_dds bc_io bc_etcs bc_platform bc_physics)
target_compile_definitions(brakecurved PRIVATE BC_VERSION="${PROJECT_VERSION}")
install(TARGETS brakecurved RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
