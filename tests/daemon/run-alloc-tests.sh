#!/usr/bin/env bash
# Zero allocations in brakecurved's steady-state cycle, measured on the
# running daemon (issue: "no allocation after start-up"): an LD_PRELOAD
# shim (alloc_count.so) counts malloc/calloc/realloc/aligned allocations
# of the main thread, which runs the fixed-step loop, in a window after
# start-up, with DDS publication on loopback (the DDS writer thread and
# Cyclone's own threads may allocate: they are not the loop) and
#   1. the CAN inputs replayed in real time from the demo log,
#   2. DDS inputs (SpeedPosition and BrakePipe from `bcurve feed --dds`),
#   3. the same with the largest movement authority the IDL holds (64
#      gradient and 64 MRSP elements, from dds_pub_inputs before the window).
# Skipped (exit 77) in sanitizer builds: ASan owns malloc.
# Usage: run-alloc-tests.sh BRAKECURVED BCURVE SHIM SOURCE_DIR DOMAIN PUB_INPUTS [sanitized]
set -u
D="$1"
BC="$2"
SHIM="$3"
SRC="$4"
DOMAIN="$5"
PUB="$6"
if [ "${7:-}" = sanitized ]; then
  echo "SKIP: the allocation count needs the plain allocator (this is a sanitizer build)"
  exit 77
fi
DEMO="$SRC/sim-feeds/demo"
TMP="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT
. "$SRC/tests/cli/lib.sh"
dds_loopback bc-alloc

# the allocations counted, or "window not reached" when the loop did not run
# through the whole window of cycles (the count would then prove nothing)
count() {
  local c to
  c="$(sed -n 's/^loop_cycles: //p' "$1")"
  to="$2"
  if [ "${c:-0}" -lt "$to" ]; then echo "window not reached (${c:-0} cycles < $to)"; return; fi
  sed -n 's/^main_thread_allocations: //p' "$1"
}

# --- 1. CAN log in real time: 16 s of the demo's approach, counted over loop cycles 100 to 150
# (start-up derives the train's model from simulated stops: a few seconds,
# more on a loaded machine, docs/margins.md)
awk '{ t = substr($1, 2, 17) + 0; if (t >= 1700000100.0 && t < 1700000116.0) print }' \
  "$DEMO/demo.candump" > "$TMP/short.candump"
sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" \
    -e "s|\"../trains/|\"$SRC/sim-feeds/trains/|" -e "s|\"../can/|\"$SRC/sim-feeds/can/|" \
    -e "s|\"demo.candump\"|\"$TMP/short.candump\"|" \
    -e "s|\"domain\": 0|\"domain\": $DOMAIN|" "$DEMO/demo.conf" > "$TMP/can.conf"
BC_ALLOC_FROM_CYCLE=100 BC_ALLOC_TO_CYCLE=150 BC_ALLOC_OUT="$TMP/can.count" LD_PRELOAD="$SHIM" \
  "$D" --config "$TMP/can.conf" --replay "$TMP/short.candump" --record "$TMP/rec1.jsonl" \
  > "$TMP/d1.out" 2> "$TMP/d1.err"
rc=$?
cycles="$(grep -c '"topic":"SupervisionLimits"' "$TMP/rec1.jsonl" 2> /dev/null)"
[ "$rc" -eq 0 ] && [ "${cycles:-0}" -ge 155 ] && ok "daemon replayed 16 s in real time ($cycles cycles, exit 0)" \
  || bad "daemon exit $rc, ${cycles:-0} cycles: $(cat "$TMP/d1.err")"
n="$(count "$TMP/can.count" 150)"
[ "$rc" -eq 0 ] && [ "$n" = 0 ] && ok "CAN inputs, DDS out: 0 allocations in the loop over 50 cycles" \
  || bad "CAN inputs: $n allocations in the loop thread (expected 0)"

# --- 2. DDS inputs: the feed publishes a KORAIL run, the daemon runs 100 cycles, counted
# over loop cycles 40 to 85 (cycles, so the length of start-up does not matter)
sed -e 's|"can": {[^}]*}|"dds": true|' "$TMP/can.conf" > "$TMP/dds.conf"
"$BC" stop --train "$SRC/sim-feeds/trains/korail-7600-20flat.json" --v0-kmh 80 --brake emergency \
  --trace "$TMP/k.csv" > /dev/null
"$BC" feed "$TMP/k.csv" --dds --train-id demo --domain "$DOMAIN" --speed 1 --cruise-s 30 \
  > "$TMP/feed.out" 2> "$TMP/feed.err" &
pids+=($!)
sleep 0.5
BC_ALLOC_FROM_CYCLE=40 BC_ALLOC_TO_CYCLE=85 BC_ALLOC_OUT="$TMP/dds.count" LD_PRELOAD="$SHIM" \
  "$D" --config "$TMP/dds.conf" --cycles 100 --record "$TMP/rec.jsonl" > "$TMP/d2.out" 2> "$TMP/d2.err"
rc=$?
[ "$rc" -eq 0 ] && ok "daemon with DDS inputs ran 100 cycles (exit 0)" || bad "daemon exit $rc: $(cat "$TMP/d2.err")"
accepted="$(grep '"topic":"Health"' "$TMP/rec.jsonl" | tail -n 1 | sed -n 's/.*"speed_position":{"accepted":\([0-9]*\).*/\1/p')"
[ "${accepted:-0}" -gt 20 ] && ok "DDS odometry accepted ($accepted samples)" || bad "DDS odometry accepted: ${accepted:-none}"
n="$(count "$TMP/dds.count" 85)"
[ "$rc" -eq 0 ] && [ "$n" = 0 ] && ok "DDS inputs and outputs: 0 allocations in the loop over 45 cycles" \
  || bad "DDS inputs: $n allocations in the loop thread (expected 0)"

# --- 3. DDS inputs and a 64 x 64 movement authority, applied before the window
"$BC" feed "$TMP/k.csv" --dds --train-id demo --domain "$DOMAIN" --speed 1 --cruise-s 20 \
  > "$TMP/feed3.out" 2> "$TMP/feed3.err" &
pids+=($!)
sleep 0.5
BC_ALLOC_FROM_CYCLE=40 BC_ALLOC_TO_CYCLE=75 BC_ALLOC_OUT="$TMP/ma.count" LD_PRELOAD="$SHIM" \
  "$D" --config "$TMP/dds.conf" --cycles 80 --record "$TMP/rec3.jsonl" > "$TMP/d3.out" 2> "$TMP/d3.err" &
d_pid=$!
pids+=($d_pid)
for _ in $(seq 600); do [ -s "$TMP/rec3.jsonl" ] && break; sleep 0.1; done
"$PUB" --domain "$DOMAIN" --train-id demo --gap-s 0 ma-64x64 > "$TMP/p3.out" 2> "$TMP/p3.err" \
  || bad "dds_pub_inputs ma-64x64: $(cat "$TMP/p3.err")"
wait "$d_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "daemon with the 64 x 64 MA ran 80 cycles (exit 0)" || bad "daemon exit $rc: $(cat "$TMP/d3.err")"
ma="$(grep '"topic":"Health"' "$TMP/rec3.jsonl" | tail -n 1 | grep -o '"movement_authority":{"accepted":[0-9]*')"
[ "$ma" = '"movement_authority":{"accepted":1' ] && ok "the 64 x 64 MA was applied" || bad "MA not applied: ${ma:-none}"
n="$(count "$TMP/ma.count" 75)"
[ "$rc" -eq 0 ] && [ "$n" = 0 ] && ok "64 gradients and 64 MRSP elements: 0 allocations in the loop over 35 cycles" \
  || bad "64 x 64 MA: $n allocations in the loop thread (expected 0)"
finish
