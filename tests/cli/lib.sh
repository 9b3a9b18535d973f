# Shared by the command-line contract tests: counters, results, and running
# a command with its exit code checked. Source it after setting TMP (a
# scratch directory); the script ends with `finish`.
pass=0
fail=0

ok() { pass=$((pass + 1)); echo "ok - $1"; }
bad() { fail=$((fail + 1)); echo "FAIL - $1"; }

# expect_exit CODE NAME CMD...: run CMD, compare its exit code; stdout and
# stderr land in $TMP/out and $TMP/err.
expect_exit() {
  local code="$1" name="$2"
  shift 2
  "$@" > "$TMP/out" 2> "$TMP/err"
  local rc=$?
  if [ "$rc" -eq "$code" ]; then ok "$name (exit $rc)"; else bad "$name: exit $rc, expected $code; stderr: $(cat "$TMP/err")"; fi
}

# bg_cleanup: for `trap bg_cleanup EXIT` in scripts that start daemons and
# feeds in the background: kill the processes listed in the array pids and
# remove $TMP.
pids=()
bg_cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  rm -rf "$TMP"
}

# The closing line ctest and CI read, and the exit status.
finish() {
  echo "$pass passed, $fail failed"
  [ "$fail" -eq 0 ]
}

# dds_loopback TAG: DDS on the loopback interface only, no multicast, peer
# 127.0.0.1, and a Cyclone discovery tag of this run's own (TAG-pid), so that
# concurrent test runs on the same domains do not see each other.
dds_loopback() {
  export CYCLONEDDS_URI='<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><Tag>'"$1-$$"'</Tag><Peers><Peer address="127.0.0.1"/></Peers><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>'
}

# scratch_dir: TMP a new scratch folder, and an array pids whose processes
# are killed at exit, when TMP is removed (for scripts that run daemons
# and feeds in the background). Call before anything else uses TMP.
scratch_dir() {
  TMP="$(mktemp -d)"
  pids=()
  trap 'for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done; rm -rf "$TMP"' EXIT
}

# need_python3 WHY: skip the test (exit 77) without python3.
need_python3() {
  command -v python3 > /dev/null || { echo "SKIP: python3 is needed $1"; exit 77; }
}

# demo_dds_conf SOURCE_DIR DOMAIN OUT: the bundled demo's daemon
# configuration with DDS inputs instead of its CAN log, on DOMAIN, its
# paths made absolute.
demo_dds_conf() {
  sed -e "s|\"demo-scenario.json\"|\"$1/sim-feeds/demo/demo-scenario.json\"|" \
      -e "s|\"../trains/|\"$1/sim-feeds/trains/|" \
      -e 's|"can": {[^}]*}|"dds": true|' \
      -e "s|\"domain\": 0|\"domain\": $2|" "$1/sim-feeds/demo/demo.conf" > "$3"
}
