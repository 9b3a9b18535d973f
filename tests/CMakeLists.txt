# Unit and reference tests (cmocka), run by ctest. Every numeric assertion
# names its tolerance and the source of the expected value.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

function(bc_unit_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_link_libraries(${name} PRIVATE bc_io bc_montecarlo bc_gamma bc_etcs bc_physics bc_stats PkgConfig::CMOCKA)
  target_compile_definitions(${name} PRIVATE
    BC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BC_ETCS_REF_DIR="${PROJECT_SOURCE_DIR}/tests/data/etcs")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endfunction()

foreach(t IN ITEMS
    test_student_t test_friction test_adhesion test_resistance test_formula
    test_pipe test_cylinder test_integrate test_train_file
    test_ref_ade19 test_ref_korail
    test_etcs_model test_conversion test_margins test_scenario test_curve test_limits
    test_targets test_onboard test_supervise test_gamma_physics test_gamma_train_model
    test_latch
    test_daemon_config test_measured_csv test_timeline test_candump test_dbc test_montecarlo
    test_montecarlo_sources test_montecarlo_check test_montecarlo_derive test_montecarlo_failures
    test_sort)
  bc_unit_test(${t})
endforeach()
# The derivation seed tests run 3 (derive) and 1 (failures) seeds under the
# sanitizers.
if(BC_SANITIZE)
  target_compile_definitions(test_montecarlo_derive PRIVATE BC_SANITIZED_BUILD=1)
  target_compile_definitions(test_montecarlo_failures PRIVATE BC_SANITIZED_BUILD=1)
endif()
# The KORAIL campaign check samples every source (a stop plan per stop):
# fewer runs in the sanitizer build (tolerances in test_montecarlo.c).
if(BC_SANITIZE)
  set_tests_properties(test_montecarlo PROPERTIES
    ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout;BC_MC_TEST_RUNS=300")
endif()

# test_onboard counts allocations of the steady cycle, test_latch of the
# latch, test_sort those of bc_sort.
target_link_options(test_onboard PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)
target_link_options(test_latch PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)
target_link_options(test_sort PRIVATE -Wl,--wrap=malloc)

# The command-line contract (options, exit codes, outputs).
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-cli-tests.sh
  $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR})

# ERA braking-curves tool reference cases (tests/data/etcs/README-reference.md):
# one ctest entry per case, run through `bcurve curves` by one runner.
file(GLOB BC_ETCS_REF_CASES ${PROJECT_SOURCE_DIR}/tests/data/etcs/*.json)
list(LENGTH BC_ETCS_REF_CASES BC_ETCS_REF_COUNT)
if(NOT BC_ETCS_REF_COUNT EQUAL 14)
  message(FATAL_ERROR "tests/data/etcs: expected the 14 ERA reference cases, found ${BC_ETCS_REF_COUNT}")
endif()
foreach(case IN LISTS BC_ETCS_REF_CASES)
  get_filename_component(case_name ${case} NAME_WE)
  add_test(NAME etcs_ref_${case_name} COMMAND bash
    ${CMAKE_CURRENT_SOURCE_DIR}/etcs/run-etcs-ref.sh $<TARGET_FILE:bcurve> ${case})
endforeach()
add_test(NAME cli_curves COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-curves-cli-tests.sh
  $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR}/tests/data/etcs)
# The rules every bcurve command shares (docs/cli.md): help CMD, aliases,
# '-' outputs, output checks, write errors, progress, --csv, format keys.
add_test(NAME cli_options COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-options-tests.sh
  $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR})

# No tracked file points into a design-note folder a clone does not have
# (scripts/check-no-shared-refs): what a user needs is in docs/ and tests/data/.
add_test(NAME no_shared_refs COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-no-shared-refs
  ${PROJECT_SOURCE_DIR})

# The layer rules of docs/architecture.md hold for every #include and every
# library target (scripts/check-layers), and the check finds violations.
find_program(PYTHON3 NAMES python3 REQUIRED)
add_test(NAME layer_rules COMMAND ${PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check-layers
  ${PROJECT_SOURCE_DIR})
add_test(NAME layer_rules_detect COMMAND bash
  ${CMAKE_CURRENT_SOURCE_DIR}/layers/run-layer-check-tests.sh ${PROJECT_SOURCE_DIR})

# Formatting is part of the build's contract (docs/style.md).
find_program(CLANG_FORMAT NAMES clang-format clang-format-14)
if(CLANG_FORMAT)
  file(GLOB_RECURSE BC_FORMATTED ${PROJECT_SOURCE_DIR}/lib/*.c ${PROJECT_SOURCE_DIR}/lib/*.h
    ${PROJECT_SOURCE_DIR}/tools/*.c ${PROJECT_SOURCE_DIR}/tools/*.h
    ${PROJECT_SOURCE_DIR}/bench/*.c ${PROJECT_SOURCE_DIR}/tests/*.c ${PROJECT_SOURCE_DIR}/tests/*.h)
  add_test(NAME clang_format COMMAND ${CLANG_FORMAT} --dry-run --Werror ${BC_FORMATTED})
endif()

# DDS (lib/ddsio/dds.c, docs/dds.md) over Cyclone DDS, loopback only: each
# entry sets its own loopback CYCLONEDDS_URI and uses its own domain ids
# (test_dds 100-107, cli_watch 110-118, display_browser 120, cli_display 122-123) so that parallel ctest runs do not
# see each other.
add_executable(test_dds test_dds.c)
target_link_libraries(test_dds PRIVATE bc_dds PkgConfig::CMOCKA)
target_compile_definitions(test_dds PRIVATE BC_TEST_DDS_DOMAIN=100)
target_link_options(test_dds PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)
add_test(NAME test_dds COMMAND test_dds)
set_tests_properties(test_dds PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout" TIMEOUT 120)
add_executable(dds_pub_limits dds_pub_limits.c)
target_link_libraries(dds_pub_limits PRIVATE bc_dds)
add_test(NAME cli_watch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-watch-tests.sh
  $<TARGET_FILE:bcurve> $<TARGET_FILE:dds_pub_limits> 110)
set_tests_properties(cli_watch PROPERTIES TIMEOUT 180)
if(CLANG_FORMAT)
  file(GLOB BC_FORMATTED_DAEMON ${PROJECT_SOURCE_DIR}/daemon/*.c ${PROJECT_SOURCE_DIR}/daemon/*.h)
  add_test(NAME clang_format_daemon COMMAND ${CLANG_FORMAT} --dry-run --Werror ${BC_FORMATTED_DAEMON})
endif()

# lib/platform (clock, CAN ports, sd_notify). The *_rt and *_socketcan
# entries run one group of the same executable and exit 77 (ctest
# "Skipped") when the machine lacks what they need: a CAN-enabled kernel
# with $BC_TEST_CAN_IF (default vcan0), or a non-sanitized build for mlockall.
foreach(t IN ITEMS test_platform_clock test_canport test_notify)
  bc_unit_test(${t})
  target_link_libraries(${t} PRIVATE bc_platform)
endforeach()
add_test(NAME test_platform_clock_rt COMMAND test_platform_clock rt)
add_test(NAME test_canport_socketcan COMMAND test_canport socketcan)
set_tests_properties(test_platform_clock_rt test_canport_socketcan PROPERTIES
  ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout" SKIP_RETURN_CODE 77)

# bcurve feed (tools/bcurve/cmd_feed.c): a measured run into a candump log
# through the DBC; feed_check decodes the log back with lib/io/bcframes.
add_executable(feed_check feed_check.c)
target_link_libraries(feed_check PRIVATE bc_io)
add_test(NAME cli_feed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-feed-tests.sh
  $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:feed_check>)

# brakecurved on the bundled demo: replay determinism, statuses, safe reaction.
add_test(NAME daemon_replay COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-replay-tests.sh
  $<TARGET_FILE:brakecurved> ${PROJECT_SOURCE_DIR})
# brakecurved and bcurve watch in two processes over loopback DDS (domain 61).
add_test(NAME daemon_dds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-dds-tests.sh
  $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} 61)
set_tests_properties(daemon_dds PROPERTIES TIMEOUT 120)
# sd_notify: READY, WATCHDOG while the loop advances (its own NOTIFY_SOCKET).
add_test(NAME daemon_notify COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-notify-tests.sh
  $<TARGET_FILE:brakecurved> ${PROJECT_SOURCE_DIR})
set_tests_properties(daemon_notify PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
# Restart on the safe side: start-up EB until standstill and a fresh MA,
# trip and EB kept in the state file, record appended on the log's time.
add_test(NAME daemon_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-restart-tests.sh
  $<TARGET_FILE:brakecurved> ${PROJECT_SOURCE_DIR})
set_tests_properties(daemon_restart PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
# Not-a-CAN-log replays, --cycles, the train id in JSON, the DDS domain
# bound, an overrun counted after a 1.5 s stall, start line and summary.
add_test(NAME daemon_defects COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-defect-tests.sh
  $<TARGET_FILE:brakecurved> ${PROJECT_SOURCE_DIR})
set_tests_properties(daemon_defects PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)
# Soak: 2 minutes in real time on the looped demo with DDS out (domain 71):
# no overrun, memory and descriptors flat (the 1-hour figures: docs/daemon.md).
# Release builds only: ASan's quarantine grows the memory by design.
if(BC_SANITIZE)
  add_test(NAME daemon_soak COMMAND ${CMAKE_COMMAND} -E echo
    "SKIP: the soak measures memory growth, which the sanitizers' quarantine makes meaningless")
  set_tests_properties(daemon_soak PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
else()
  add_test(NAME daemon_soak COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/soak.sh
    $<TARGET_FILE:brakecurved> ${PROJECT_SOURCE_DIR} 120 71)
  set_tests_properties(daemon_soak PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)
endif()
# The README's HIL commands exactly as written (DDS domain 0 over
# sim-feeds/dds/cyclonedds-loopback.xml, in a private network namespace
# when unshare is permitted): the whole demo in real time, 150 s, so in the
# release build only (the commands are the same in every build).
if(BC_SANITIZE)
  add_test(NAME readme_hil COMMAND ${CMAKE_COMMAND} -E echo
    "SKIP: the README's HIL commands (150 s in real time) run in the release build")
  set_tests_properties(readme_hil PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
else()
  add_test(NAME readme_hil COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-readme-hil-tests.sh
    ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(readme_hil PROPERTIES TIMEOUT 300)
endif()
# brakecurved with DDS inputs fed by `bcurve feed --dds` over loopback DDS (domain 62);
# dds_pub_inputs publishes MovementAuthority and TrainData samples to it.
add_executable(dds_pub_inputs dds_pub_inputs.c)
target_link_libraries(dds_pub_inputs PRIVATE bc_dds)
add_test(NAME daemon_dds_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-dds-input-tests.sh
  $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} 62 $<TARGET_FILE:dds_pub_inputs>)
set_tests_properties(daemon_dds_inputs PROPERTIES TIMEOUT 120)
# After a restart whose last MA came from DDS, EB until a DDS MA (domain 72).
add_test(NAME daemon_restart_dds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-restart-dds-tests.sh
  $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} 72 $<TARGET_FILE:dds_pub_inputs>)
set_tests_properties(daemon_restart_dds PROPERTIES TIMEOUT 120)
# DDS Security (docs/security.md) with the test PKI of scripts/make-test-pki
# (domain 66): intruders change nothing, the trackside identity does, fake
# limits reach no display, bad documents stop the start.
add_test(NAME daemon_dds_security COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-dds-security-tests.sh
  $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} 66
  $<TARGET_FILE:dds_pub_inputs> $<TARGET_FILE:dds_pub_limits>)
set_tests_properties(daemon_dds_security PROPERTIES TIMEOUT 240)
# The input latch's fault suite (tests/daemon/faults.tsv, one row per fault):
# fault-injected copies of the demo's log replayed through the daemon, and
# DDS faults in real time on loopback (domain 68) from dds_pub_inputs.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
foreach(p IN ITEMS can dds)
  add_test(NAME daemon_faults_${p} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-fault-tests.sh
    $<TARGET_FILE:brakecurved> $<TARGET_FILE:dds_pub_inputs> ${PROJECT_SOURCE_DIR} 68 ${p})
  set_tests_properties(daemon_faults_${p} PROPERTIES TIMEOUT 300)
endforeach()
# `bcurve feed --replay`: the demo's log paced onto DDS into brakecurved, with
# bcurve watch (domain 63); onto SocketCAN (skipped, exit 77, without AF_CAN).
add_test(NAME feed_replay_dds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-feed-replay-tests.sh
  dds $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} 63)
set_tests_properties(feed_replay_dds PROPERTIES TIMEOUT 120)
add_test(NAME feed_replay_socketcan COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-feed-replay-tests.sh
  can $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR})
set_tests_properties(feed_replay_socketcan PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
# `bcurve montecarlo`: JSON keys, thread-count independence, KORAIL, SVG, exit codes.
add_test(NAME cli_montecarlo COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-montecarlo-tests.sh
  $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR})
# lib/sweep (docs/sweep.md): controller, pipe delay, cylinder rate, adhesion,
# energy, pool, grid and shards, profile reader.
bc_unit_test(test_sweep)
target_link_libraries(test_sweep PRIVATE bc_sweep)
# `bcurve sweep`: shard union = unsharded run, thread-count invariance,
# manifest, bad arguments, the Slurm array script.
add_test(NAME cli_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-sweep-tests.sh
  $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_sweep PROPERTIES TIMEOUT 300)

# bcurve diagnose: unit tests of the numerics, and the statistical proof on
# generated cases (release only: skipped with a message under the
# sanitizers, where it would take many minutes).
bc_unit_test(test_diagnose dg_cases.c)
target_link_libraries(test_diagnose PRIVATE bc_diagnose)
bc_unit_test(test_diagnose_read)
target_link_libraries(test_diagnose_read PRIVATE bc_diagnose)
bc_unit_test(test_diagnose_terms)
target_link_libraries(test_diagnose_terms PRIVATE bc_diagnose)
find_package(Threads REQUIRED)
add_executable(test_diagnose_suite test_diagnose_suite.c dg_cases.c)
target_link_libraries(test_diagnose_suite PRIVATE bc_diagnose Threads::Threads)
target_compile_definitions(test_diagnose_suite PRIVATE BC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(BC_SANITIZE)
  target_compile_definitions(test_diagnose_suite PRIVATE BC_SANITIZED_BUILD=1)
endif()
add_test(NAME test_diagnose_suite COMMAND test_diagnose_suite)
set_tests_properties(test_diagnose_suite PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
# `bcurve synth` and `bcurve diagnose`: JSON keys, --out files, model.json,
# summary mode on the published ADE 19 runs, errors and exit codes.
add_test(NAME cli_diagnose COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-diagnose-tests.sh
  $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_diagnose PROPERTIES TIMEOUT 300)
# No allocation in the running daemon's loop thread (LD_PRELOAD counter),
# CAN and DDS inputs, DDS out (domain 64); skipped under the sanitizers.
add_library(alloc_count SHARED daemon/alloc_count.c)
target_compile_options(alloc_count PRIVATE -fno-sanitize=all -Wno-missing-prototypes)
target_link_options(alloc_count PRIVATE -fno-sanitize=all)
set(BC_ALLOC_SANITIZED "")
if(BC_SANITIZE)
  set(BC_ALLOC_SANITIZED sanitized)
endif()
add_test(NAME daemon_alloc COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-alloc-tests.sh
  $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> $<TARGET_FILE:alloc_count> ${PROJECT_SOURCE_DIR} 64
  $<TARGET_FILE:dds_pub_inputs> ${BC_ALLOC_SANITIZED})
set_tests_properties(daemon_alloc PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

# The margin case's validation (docs/margins.md): the three KORAIL trains at
# 0.99 and 0.999 and ADE 19 at 0.99, every source, the model derived for the
# train's max_speed_kmh checked from 60 and 120 km/h (ADE 19: 50 and 80);
# every row must hold. Release build only (skipped under the sanitizers).
set(BC_MARGINS_SANITIZED "")
if(BC_SANITIZE)
  set(BC_MARGINS_SANITIZED --sanitized)
endif()
add_test(NAME margins_subset COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/margins-table
  --subset --bcurve $<TARGET_FILE:bcurve> ${BC_MARGINS_SANITIZED})
set_tests_properties(margins_subset PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# Floods of other trains' TrainData and odometry (domain 67): the daemon's
# memory stays flat and its own train's feed applied (docs/dds.md, "Resource
# limits"); skipped in sanitizer builds like daemon_alloc.
add_test(NAME daemon_dds_flood COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/run-dds-flood-tests.sh
  $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} 67
  $<TARGET_FILE:dds_pub_inputs> ${BC_ALLOC_SANITIZED})
set_tests_properties(daemon_dds_flood PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77)

# bcurve display in a real browser (tests/browser/, docs/display.md): the
# demo's approach in real time through brakecurved, loopback DDS (domain
# 120) and Debian's chromium driven by playwright-core; screenshots of
# every status in browser-screenshots/. Skipped without chromium or
# tests/browser/node_modules (npm ci). About 25 s.
add_test(NAME display_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run-browser-tests.sh
  $<TARGET_FILE:brakecurved> $<TARGET_FILE:bcurve> ${PROJECT_SOURCE_DIR} 120
  ${CMAKE_CURRENT_BINARY_DIR}/browser-screenshots)
set_tests_properties(display_browser PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
# bcurve display's command line, HTTP and event stream without a browser
# (a record played; DDS on domains 122 and 123, the latter secured).
add_test(NAME cli_display COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run-display-tests.sh
  $<TARGET_FILE:bcurve> $<TARGET_FILE:brakecurved> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:dds_pub_limits> 122
  $<TARGET_FILE:limits_subscriber>)
set_tests_properties(cli_display PROPERTIES TIMEOUT 120)
