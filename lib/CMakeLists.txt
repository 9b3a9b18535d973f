# The pure library: physics, statistics and file parsers. No global state,
# no I/O beyond what the caller hands in. GSL is deliberately not linked.
add_library(bc_physics STATIC
  stats/student_t.c stats/rng.c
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
target_link_libraries(bc_physics PUBLIC m)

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
  etcs/supervise.c
  etcs/sbfeedback.c
  etcs/gamma_physics.c
  etcs/gamma_draws.c
  stats/montecarlo.c
  stats/mc_sample.c
  stats/mc_check.c
)
target_include_directories(bc_etcs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# stats/montecarlo.c splits its runs over POSIX threads.
find_package(Threads REQUIRED)
target_link_libraries(bc_etcs PUBLIC bc_physics m Threads::Threads)

# File readers (jansson): every error names the file, the place and the value.
add_library(bc_io STATIC
  io/json_util.c
  io/slurp.c
  io/train_file.c
  io/scenario.c
  io/daemon_config.c
  io/measured_csv.c
  io/summary_csv.c
  io/candump.c
  io/dbc.c
  io/dbc_codec.c
  io/bcframes.c
)
target_include_directories(bc_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_io PUBLIC bc_etcs bc_physics PkgConfig::JANSSON)

# The OS behind interfaces (docs: ARCHITECTURE.md, STYLE.md "pure core, thin
# edges"): clock (monotonic / simulated), CAN ports (SocketCAN, candump log,
# socketpair), sd_notify. Linux-only; the log port reads through bc_io's
# candump reader.
add_library(bc_platform STATIC
  platform/clock.c
  platform/canport.c
  platform/canport_socketcan.c
  platform/notify.c
)
target_include_directories(bc_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_platform PUBLIC bc_io)

# The data-generation sweep (MODEL.md section 8, docs/sweep.md): one ride of
# a seeded freight consist along a speed profile, the grid and its shards.
# Pure numerics, no I/O, no allocation.
add_library(bc_sweep STATIC
  sweep/sweep.c
  sweep/grid.c
  sweep/profile.c
)
target_include_directories(bc_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_sweep PUBLIC bc_physics m)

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
)
target_include_directories(bc_diagnose PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_diagnose PUBLIC bc_io bc_physics m)
