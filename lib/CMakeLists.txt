# The pure library: one folder per layer, one static target per folder, and
# each target links only the layers below it (docs/architecture.md; the
# layer_rules test checks the #include lines against the same table):
#   stats -> physics -> etcs -> gamma -> montecarlo
#   physics, etcs -> io -> platform; physics, stats -> sweep;
#   io, physics, stats -> diagnose; etcs -> ddsio (DDS, the IDL types)
# No global state, no I/O beyond what the caller hands in. GSL is
# deliberately not linked.

# Student-t distribution and the seeded random number generator.
add_library(bc_stats STATIC
  stats/student_t.c
  stats/rng.c
  stats/sort.c
)
target_include_directories(bc_stats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_stats PUBLIC m)

# Train physics: adhesion, resistance, friction, pipe, cylinder, integration,
# formulas.
add_library(bc_physics STATIC
  physics/adhesion.c
  physics/resistance.c
  physics/friction.c
  physics/pipe.c
  physics/cylinder.c
  physics/train.c
  physics/effects.c
  physics/integrate.c
  physics/formula.c
)
target_include_directories(bc_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_physics PUBLIC bc_stats m)

# ETCS curves and supervision (SUBSET-026 3.13): no I/O, no allocation after
# init.
add_library(bc_etcs STATIC
  etcs/model.c
  etcs/conversion.c
  etcs/margins.c
  etcs/context.c
  etcs/curve.c
  etcs/limits.c
  etcs/targets.c
  etcs/onboard.c
  etcs/latch.c
  etcs/supervise.c
  etcs/sbfeedback.c
)
target_include_directories(bc_etcs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_etcs PUBLIC bc_physics m)

# Gamma braking models derived from the train's physics (docs/gamma-physics.md):
# the ETCS model a train file gives, and its validation by drawn trains.
add_library(bc_gamma STATIC
  gamma/gamma_physics.c
  gamma/gamma_draws.c
)
target_include_directories(bc_gamma PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_gamma PUBLIC bc_etcs bc_physics bc_stats m)

# Monte Carlo of stopping distances and the braking-curve check
# (docs/montecarlo.md): splits its runs over POSIX threads.
find_package(Threads REQUIRED)
add_library(bc_montecarlo STATIC
  montecarlo/montecarlo.c
  montecarlo/mc_sample.c
  montecarlo/mc_check.c
  montecarlo/mc_derive.c
  montecarlo/train_model.c
)
target_include_directories(bc_montecarlo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_montecarlo PUBLIC bc_gamma bc_physics bc_stats m Threads::Threads)

# File readers (jansson): every error names the file, the place and the value.
add_library(bc_io STATIC
  io/json_util.c
  io/slurp.c
  io/train_file.c
  io/train_file_write.c
  io/scenario.c
  io/scenario_train.c
  io/daemon_config.c
  io/measured_csv.c
  io/measured_csv_write.c
  io/summary_csv.c
  io/timeline.c
  io/candump.c
  io/dbc.c
  io/dbc_codec.c
  io/bcframes.c
)
target_include_directories(bc_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_io PUBLIC bc_etcs bc_physics PkgConfig::JANSSON)

# The OS behind interfaces (docs: docs/architecture.md, docs/style.md "pure core, thin
# edges"): clock (monotonic / simulated), CAN ports (SocketCAN, candump log,
# socketpair), sd_notify. Linux-only; the log port reads through bc_io's
# candump reader.
add_library(bc_platform STATIC
  platform/clock.c
  platform/canport.c
  platform/canport_socketcan.c
  platform/canport_log.c
  platform/canport_pair.c
  platform/notify.c
  platform/rt.c
)
target_include_directories(bc_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_platform PUBLIC bc_io)

# The data-generation sweep (docs/model.md section 8, docs/sweep.md): one ride of
# a seeded freight consist along a speed profile, the grid and its shards
# (pure numerics, no allocation), and the run of a range of rides on threads
# with its tables compressed by zstd (libzstd-dev) into the caller's streams.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(bc_sweep STATIC
  sweep/sweep.c
  sweep/grid.c
  sweep/profile.c
  sweep/table.c
  sweep/run.c
)
target_include_directories(bc_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_sweep PUBLIC bc_physics bc_stats m PkgConfig::ZSTD Threads::Threads)

# The discrepancy workflow (docs/diagnose.md): runs against simulations,
# bounded Levenberg-Marquardt, the effect library, the decision. Allocates
# (a tool, not the daemon's cycle); deterministic.
add_library(bc_diagnose STATIC
  diagnose/dgrun.c
  diagnose/synth.c
  diagnose/lm.c
  diagnose/effects_lib.c
  diagnose/fitmodel.c
  diagnose/diagnose.c
  diagnose/adequacy.c
  diagnose/discover.c
)
target_include_directories(bc_diagnose PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_diagnose PUBLIC bc_io bc_physics bc_stats m)

# The DDS entities and QoS of one train (ddsio/dds.h, docs/dds.md), shared
# by the daemon, the tools (bcurve watch, feed) and the tests; the names of
# the IDL's enums. dds.c checks that the IDL enums mirror the library's.
# ddsio/dds_security.c: the DDS Security documents and Cyclone's plugins
# (docs/security.md).
add_library(bc_dds STATIC
  ddsio/dds.c
  ddsio/dds_security.c
  ddsio/decode.c
)
target_include_directories(bc_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_dds PUBLIC bc_idl_types bc_etcs)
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
