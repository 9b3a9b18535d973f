#!/usr/bin/env bash
# `bcurve feed --replay` (tools/bcurve/feed_replay.c): a candump log paced
# onto DDS or SocketCAN.
#   dds: the demo's approach (log time 111 s to 123 s) replayed in real
#        time onto loopback DDS into brakecurved (inputs.dds, 20 ms cycle;
#        real time, because the input latch checks the position against
#        the integrated speed: a faster replay is implausible odometry), with
#        `bcurve watch` in a third process: the supervision passes through
#        Indication, Warning and Intervention, in order, at the watcher.
#   can: onto a SocketCAN interface ($BC_TEST_CAN_IF, default vcan0). On a
#        kernel without AF_CAN the command must fail with a clear message;
#        the test then reports itself skipped (exit 77), never passed.
# Usage: run-feed-replay-tests.sh dds BRAKECURVED BCURVE SOURCE_DIR DOMAIN
#        run-feed-replay-tests.sh can BCURVE SOURCE_DIR
set -u
MODE="$1"
shift
TMP="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT

if [ "$MODE" = "can" ]; then
  BC="$1"
  SRC="$2"
  . "$SRC/tests/cli/lib.sh"
  IF="${BC_TEST_CAN_IF:-vcan0}"
  awk '{ t = substr($1, 2, 17) + 0; if (t < 1700000002.0) print }' "$SRC/sim-feeds/demo/demo.candump" > "$TMP/short.candump"
  "$BC" feed --replay "$TMP/short.candump" --can "$IF" --rate 10 > "$TMP/out" 2> "$TMP/err"
  rc=$?
  if [ "$rc" -eq 1 ] && grep -q "^bcurve feed: --can $IF: SocketCAN is not available on this machine: the kernel has no CAN support" "$TMP/err"; then
    echo "SKIP: no SocketCAN on this kernel; bcurve feed reported it: $(cat "$TMP/err")"
    exit 77
  fi
  if [ "$rc" -eq 1 ] && grep -q "no such CAN interface" "$TMP/err"; then
    echo "SKIP: the kernel has CAN but no interface $IF (set BC_TEST_CAN_IF): $(cat "$TMP/err")"
    exit 77
  fi
  [ "$rc" -eq 0 ] && ok "replayed onto $IF (exit 0)" || bad "exit $rc: $(cat "$TMP/err")"
  want=$(wc -l < "$TMP/short.candump")
  grep -q "\"sent\": $want," "$TMP/out" && ok "all $want frames sent" || bad "summary: $(cat "$TMP/out")"
  finish
  exit $?
fi

D="$1"
BC="$2"
SRC="$3"
DOMAIN="$4"
DEMO="$SRC/sim-feeds/demo"
. "$SRC/tests/cli/lib.sh"
dds_loopback bc-feed-replay

awk '{ t = substr($1, 2, 17) + 0; if (t >= 1700000111.0 && t < 1700000123.0) print }' "$DEMO/demo.candump" > "$TMP/approach.candump"
# the demo's configuration with DDS inputs instead of the CAN log, a 20 ms cycle
sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" \
    -e "s|\"../trains/|\"$SRC/sim-feeds/trains/|" \
    -e 's|"can": {[^}]*}|"dds": true|' -e 's|"cycle_ms": 100|"cycle_ms": 20|' \
    -e "s|\"domain\": 0|\"domain\": $DOMAIN|" "$DEMO/demo.conf" > "$TMP/dds.conf"
grep -q '"cycle_ms": 20' "$TMP/dds.conf" && ok "config: DDS inputs, 20 ms cycle" || bad "config not rewritten"

expect_exit 2 "--replay without --dds or --can" "$BC" feed --replay "$TMP/approach.candump"
expect_exit 2 "--replay --dds without --dbc" "$BC" feed --replay "$TMP/approach.candump" --dds
expect_exit 2 "--rate with --as-fast-as-possible" "$BC" feed --replay "$TMP/approach.candump" --dds \
  --dbc "$SRC/sim-feeds/can/brakecurve.dbc" --rate 2 --as-fast-as-possible
expect_exit 2 "--rate out of range" "$BC" feed --replay "$TMP/approach.candump" --dds \
  --dbc "$SRC/sim-feeds/can/brakecurve.dbc" --rate 0
expect_exit 1 "a missing log" "$BC" feed --replay "$TMP/none.candump" --can vcan0
grep -q "^bcurve feed: --replay: cannot read '$TMP/none.candump': No such file or directory$" "$TMP/err" && ok "the missing log named" || bad "stderr: $(cat "$TMP/err")"
expect_exit 0 "feed --replay --help" "$BC" feed --replay x --help
grep -q -- "--as-fast-as-possible" "$TMP/out" && ok "help documents the pacing" || bad "help: $(cat "$TMP/out")"

"$BC" watch --json --train-id demo --domain "$DOMAIN" --timeout-s 120 > "$TMP/watch.jsonl" 2> "$TMP/watch.err" &
watch_pid=$!
pids+=($watch_pid)
"$D" --config "$TMP/dds.conf" --record "$TMP/rec.jsonl" > "$TMP/d.out" 2> "$TMP/d.err" &
d_pid=$!
pids+=($d_pid)
expect_exit 0 "the approach replayed in real time onto DDS" "$BC" feed --replay "$TMP/approach.candump" --dds \
  --dbc "$SRC/sim-feeds/can/brakecurve.dbc" --domain "$DOMAIN" --rate 1
cp "$TMP/out" "$TMP/replay.json"
frames=$(wc -l < "$TMP/approach.candump")
grep -q "\"frames\": $frames," "$TMP/replay.json" && ok "every frame of the log replayed ($frames)" || bad "summary: $(cat "$TMP/replay.json")"
grep -q "\"speed_position\": $((frames / 3))," "$TMP/replay.json" && ok "one SpeedPosition per period" || bad "summary: $(cat "$TMP/replay.json")"
dur=$(sed -n 's/^ *"duration_s": \([0-9.eE+-]*\),*$/\1/p' "$TMP/replay.json")
# 12 s of log at rate 1: 12 s (+ 1 s for the end's 0.2 s linger and scheduling on a loaded machine)
awk -v d="$dur" 'BEGIN { exit !(d >= 11.9 && d <= 13.0) }' && ok "paced: $dur s for 12 s of log at rate 1" || bad "took $dur s"
sleep 0.5
kill -INT "$d_pid"
wait "$d_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "daemon stopped (exit 0)" || bad "daemon exit $rc: $(cat "$TMP/d.err")"
sleep 0.5
kill -INT "$watch_pid" 2> /dev/null
wait "$watch_pid" 2> /dev/null

# the supervised cycles (not the safe reaction before the first and after the last sample)
seq=$(grep '"topic":"SupervisionLimits"' "$TMP/watch.jsonl" | grep '"safe_reason":"none"' | grep -o '"status":"[A-Za-z_]*"' | uniq | cut -d'"' -f4 | tr '\n' ' ' | tr 'A-Z' 'a-z')
case "$seq" in
  *indication*warning*intervention*) ok "status sequence at the watcher in order: $seq" ;;
  *) bad "status sequence at the watcher: $seq; stderr: $(cat "$TMP/watch.err")" ;;
esac
rseq=$(grep '"topic":"SupervisionLimits"' "$TMP/rec.jsonl" | grep '"safe_reason":"none"' | sed 's/.*"status":"\([a-z]*\)".*/\1/' | uniq | tr '\n' ' ')
case "$rseq" in
  "normal indication overspeed warning intervention "*) ok "daemon record: $rseq" ;;
  *) bad "daemon record: $rseq" ;;
esac
finish
