add_executable(bcurve
  main.c
  args.c
  cmd_stop.c
  cmd_formula.c
  cmd_curves.c
  curves_train.c
  curves_svg.c
  plot.c
  cmd_watch.c
  dds_json.c
  cmd_display.c
  cmd_feed.c
  feed_replay.c
  cmd_montecarlo.c
  cmd_diagnose.c
  cmd_synth.c
  dg_files.c
  dg_report.c
  cmd_sweep.c
  sweep_manifest.c
)
target_link_libraries(bcurve PRIVATE bc_io bc_montecarlo bc_gamma bc_etcs bc_physics bc_dds PkgConfig::JANSSON)
target_link_libraries(bcurve PRIVATE bc_diagnose)
# bcurve feed --replay paces logs through lib/platform's CAN ports.
target_link_libraries(bcurve PRIVATE bc_platform)
target_compile_definitions(bcurve PRIVATE BC_VERSION="${PROJECT_VERSION}")
# bcurve sweep: lib/sweep runs the rides (threads, zstd tables).
target_link_libraries(bcurve PRIVATE bc_sweep)
install(TARGETS bcurve RUNTIME DESTINATION bin)

# bcurve display: HTTP and Server-Sent Events on libmicrohttpd
# (libmicrohttpd-dev); the page is web/, read at run time from the
# installed share/brakecurve/web or, in a build tree, from the sources.
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
find_package(Threads REQUIRED)
target_link_libraries(bcurve PRIVATE PkgConfig::MHD Threads::Threads)
target_compile_definitions(bcurve PRIVATE BC_WEB_SOURCE_DIR="${PROJECT_SOURCE_DIR}/web")
install(FILES
  ${PROJECT_SOURCE_DIR}/web/index.html
  ${PROJECT_SOURCE_DIR}/web/display.css
  ${PROJECT_SOURCE_DIR}/web/display.js
  ${PROJECT_SOURCE_DIR}/web/svg.js
  ${PROJECT_SOURCE_DIR}/web/dmi.js
  ${PROJECT_SOURCE_DIR}/web/engineering.js
  DESTINATION ${CMAKE_INSTALL_DATADIR}/brakecurve/web)
