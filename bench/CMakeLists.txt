# Benchmarks print their figures; they are not tests (the machine is noisy).
add_executable(bench-stop bench_stop.c)
target_link_libraries(bench-stop PRIVATE bc_io bc_physics)
target_compile_definitions(bench-stop PRIVATE BC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench-curves bench_curves.c)
target_link_libraries(bench-curves PRIVATE bc_io bc_etcs bc_physics)
target_compile_definitions(bench-curves PRIVATE BC_ETCS_REF_DIR="${PROJECT_SOURCE_DIR}/tests/data/etcs")

add_executable(bench-cycle bench_cycle.c)
target_link_libraries(bench-cycle PRIVATE bc_io bc_gamma bc_etcs bc_platform bc_physics)
target_compile_definitions(bench-cycle PRIVATE BC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench-montecarlo bench_montecarlo.c)
target_link_libraries(bench-montecarlo PRIVATE bc_io bc_montecarlo bc_physics)
target_compile_definitions(bench-montecarlo PRIVATE BC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench-sweep bench_sweep.c)
target_link_libraries(bench-sweep PRIVATE bc_sweep)
target_compile_definitions(bench-sweep PRIVATE BC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench-diagnose bench_diagnose.c ${PROJECT_SOURCE_DIR}/tests/dg_cases.c)
target_include_directories(bench-diagnose PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench-diagnose PRIVATE bc_diagnose)
target_compile_definitions(bench-diagnose PRIVATE BC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# bench-display (display-latency.js): publication -> page update p99 through
# Debian's chromium; needs node and tests/browser/node_modules (npm ci).
add_custom_target(bench-display
  COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/display-latency.js $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve>
  DEPENDS brakecurved bcurve USES_TERMINAL)
