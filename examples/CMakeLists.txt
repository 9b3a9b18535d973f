# Examples built with the project (CI builds them): a DDS subscriber of the
# supervision limits on Cyclone's own API and the generated types.
add_executable(limits_subscriber limits_subscriber.c)
target_link_libraries(limits_subscriber PRIVATE bc_idl_types)
