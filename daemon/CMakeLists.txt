# The daemon. Its headers (daemon.h) are its own: nothing else includes
# this folder.
add_executable(brakecurved main.c loop.c inputs.c record.c publish.c dds_inputs.c restart.c
  train_data.c)
target_link_libraries(brakecurved PRIVATE bc_dds bc_io bc_montecarlo bc_gamma bc_etcs bc_platform bc_physics)
target_compile_definitions(brakecurved PRIVATE BC_VERSION="${PROJECT_VERSION}")
install(TARGETS brakecurved RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
