#!/usr/bin/env bash
# The daemon and a watcher in separate processes over loopback DDS: the demo's
# status sequence arrives in order at `bcurve watch`. Real time: the 12 s of
# the demo around the approach (log time 111 s to 123 s).
# Usage: run-dds-tests.sh BRAKECURVED BCURVE SOURCE_DIR DOMAIN
set -u
D="$1"
BC="$2"
SRC="$3"
DOMAIN="$4"
DEMO="$SRC/sim-feeds/demo"
TMP="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT
. "$SRC/tests/cli/lib.sh"

dds_loopback bc-daemon-dds

awk '{ t = substr($1, 2, 17) + 0; if (t >= 1700000111.0 && t < 1700000123.0) print }' "$DEMO/demo.candump" > "$TMP/approach.candump"
sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" \
    -e "s|\"../trains/|\"$SRC/sim-feeds/trains/|" -e "s|\"../can/|\"$SRC/sim-feeds/can/|" \
    -e "s|\"domain\": 0|\"domain\": $DOMAIN|" "$DEMO/demo.conf" > "$TMP/demo.conf"

"$BC" watch --json --train-id demo --domain "$DOMAIN" --timeout-s 600 > "$TMP/watch.jsonl" 2> "$TMP/watch.err" &
pids+=($!)
watch_pid=$!
sleep 1.5
expect_exit 0 "daemon publishes the approach in real time" "$D" --config "$TMP/demo.conf" --replay "$TMP/approach.candump"
sleep 1
kill -INT "$watch_pid" 2> /dev/null
wait "$watch_pid" 2> /dev/null

n=$(grep -c '"topic":"SupervisionLimits"' "$TMP/watch.jsonl")
[ "$n" -ge 100 ] && ok "watcher received $n limit samples" || bad "watcher received $n limit samples; stderr: $(cat "$TMP/watch.err")"
seq=$(grep '"topic":"SupervisionLimits"' "$TMP/watch.jsonl" | grep -o '"status":"[A-Za-z_]*"' | uniq | tr '\n' ' ' | tr 'A-Z' 'a-z')
case "$seq" in
  *normal*indication*overspeed*warning*intervention*) ok "status sequence in order: $seq" ;;
  *) bad "status sequence: $seq" ;;
esac
cycles=$(grep '"topic":"SupervisionLimits"' "$TMP/watch.jsonl" | grep -o '"cycle":[0-9]*' | cut -d: -f2)
if [ -n "$cycles" ] && printf '%s\n' $cycles | awk 'NR > 1 && $1 <= prev { exit 1 } { prev = $1 }'; then ok "cycles arrive in increasing order"; else bad "cycles out of order"; fi
finish
