#!/usr/bin/env bash
# Restart with DDS inputs (docs/daemon.md, "Restart on the safe side"): the
# last MA came from DDS (state file ma_source "dds"), so after a restart the
# configuration's MA is not taken in its place: the EB stays commanded
# (start_up) until a DDS MovementAuthority is accepted, then the train is
# supervised against that MA. With ma_source "config" the configuration's MA
# is the fresh one. The feed runs at 30 km/h (the demo's configuration
# allows a start at speed). A missing state file (previous state unknown)
# with the train at standstill and no DDS MA: the EB stays commanded.
# Usage: run-restart-dds-tests.sh BRAKECURVED BCURVE SOURCE_DIR DOMAIN PUB_INPUTS
set -u
D="$1"
BC="$2"
SRC="$(cd "$3" && pwd)"
DOMAIN="$4"
PUB="$5"
DEMO="$SRC/sim-feeds/demo"
. "$SRC/tests/cli/lib.sh"
scratch_dir
dds_loopback bc-restart-dds

sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" \
    -e "s|\"../trains/|\"$SRC/sim-feeds/trains/|" \
    -e 's|"can": {[^}]*}|"dds": true|' \
    -e "s|\"domain\": 0|\"domain\": $DOMAIN|" "$DEMO/demo.conf" > "$TMP/dds.conf"
expect_exit 0 "stop --trace KORAIL 30 km/h" "$BC" stop --train "$SRC/sim-feeds/trains/korail-7600-20flat.json" \
  --v0-kmh 30 --brake emergency --trace "$TMP/k30.csv"
state() { echo '{"format":"brakecurve-daemon-state/1","train_id":"demo","time_ns":0,"trip":false,"eb":false,"ma_source":"'"$1"'"}' > "$TMP/st"; }

run() { # run RECORD [PUBLISH [RUN]]: the daemon 100 cycles, the feed, and the MA after 2 s if asked
  "$D" --config "$TMP/dds.conf" --record "$1" --cycles 100 --state "$TMP/st" > "$TMP/d.out" 2> "$TMP/d.err" &
  local d_pid=$!
  pids+=($d_pid)
  "$BC" feed "${3:-$TMP/k30.csv}" --dds --train-id demo --domain "$DOMAIN" --cruise-s 30 --start-m 1850 > "$TMP/feed.out" 2> "$TMP/feed.err" &
  local feed_pid=$!
  pids+=($feed_pid)
  for _ in $(seq 600); do [ -s "$1" ] && break; sleep 0.1; done
  if [ "${2:-}" = publish ]; then
    sleep 2
    expect_exit 0 "dds_pub_inputs publishes an MA (EoA 2000 m)" "$PUB" --domain "$DOMAIN" --train-id demo --gap-s 0.5 ma-eoa-2000
  fi
  wait "$d_pid"
  local rc=$?
  kill "$feed_pid" 2> /dev/null
  [ "$rc" -eq 0 ] && ok "daemon ran 100 cycles (exit 0)" || bad "daemon exit $rc: $(cat "$TMP/d.err")"
}

# --- the last MA was a DDS one
state dds
run "$TMP/rec.jsonl" publish
grep -q "state: restored $TMP/st, start: EB until a DDS MA" "$TMP/d.err" && ok "start line: EB until a DDS MA" || bad "start line: $(grep '^brakecurved ' "$TMP/d.err")"
# "safe_reason front+target_distance" of every limit line, in order
grep '"topic":"SupervisionLimits"' "$TMP/rec.jsonl" | sed -e 's/.*"safe_reason":"\([a-z_]*\)".*"front_m":\([^,]*\),.*"target_distance_m":\([^,]*\),.*/\1 \2 \3/' \
  | awk '{ if ($2 == "null" || $3 == "null") print $1, "-"; else printf "%s %.3f\n", $1, $2 + $3 }' > "$TMP/lim.txt"
first_none=$(grep -n '^none' "$TMP/lim.txt" | head -n 1 | cut -d: -f1)
[ -n "$first_none" ] && ok "supervised from line $first_none on" || bad "never released: $(sort "$TMP/lim.txt" | uniq -c | tr '\n' ' ')"
head -n $((${first_none:-1} - 1)) "$TMP/lim.txt" | grep -q -v '^start_up\|^speed_unknown' && bad "a cycle before the MA not under the start-up EB" || ok "every cycle before the DDS MA under EB (start_up)"
head -n $((${first_none:-1} - 1)) "$TMP/lim.txt" | grep -q '^start_up' && ok "safe reason start_up while the odometry is valid" || bad "no start_up"
[ "$(tail -n +"${first_none:-1}" "$TMP/lim.txt" | grep '^none' | cut -d' ' -f2 | grep -v '^-$' | sort -u | tr '\n' ' ')" = "2000.000 " ] \
  && ok "supervised against the DDS MA's EoA (2000 m), never the configuration's" || bad "targets: $(tail -n +"${first_none:-1}" "$TMP/lim.txt" | cut -d' ' -f2 | sort -u | tr '\n' ' ')"
grep -q '"ma_source":"dds"' "$TMP/st" && ok "state file keeps ma_source dds" || bad "state file: $(cat "$TMP/st")"

# --- the last MA was the configuration's: it is the fresh one
state config
run "$TMP/rec2.jsonl"
grep -q "start: supervising" "$TMP/d.err" && ok "ma_source config: supervising at once" || bad "start line: $(grep '^brakecurved ' "$TMP/d.err")"
grep -q '"safe_reason":"start_up"' "$TMP/rec2.jsonl" && bad "start_up with the configuration's MA" || ok "no start-up EB"

# --- no state file yet, at standstill, no DDS MA: the safe state holds
{ head -n 3 "$TMP/k30.csv"; awk 'BEGIN { for (i = 0; i <= 300; i++) printf "%.2f,0,0,0,4.5,0,1,1,1,0\n", i / 10 }'; } > "$TMP/still.csv"
rm -f "$TMP/st"
run "$TMP/rec3.jsonl" no "$TMP/still.csv"
grep -q "state file $TMP/st missing: previous state unknown, EB until standstill and a DDS movement authority" "$TMP/d.err" && ok "missing state file named" || bad "stderr: $(cat "$TMP/d.err")"
n_still=$(grep '"topic":"SupervisionLimits"' "$TMP/rec3.jsonl" | grep -c '"v_est_mps":0,')
[ "$n_still" -ge 50 ] && ok "$n_still cycles at standstill" || bad "only $n_still cycles at standstill: $(cat "$TMP/feed.err")"
grep '"topic":"SupervisionLimits"' "$TMP/rec3.jsonl" | grep -q '"eb":false' && bad "EB released without an MA" || ok "EB every cycle: standstill without an MA stays in the safe state"
grep '"topic":"SupervisionLimits"' "$TMP/rec3.jsonl" | grep '"v_est_mps":0,' | grep -q '"safe_reason":"start_up"' && ok "safe reason start_up at standstill" || bad "no start_up at standstill"
finish
