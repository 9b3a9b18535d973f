#!/usr/bin/env bash
# DDS floods against brakecurved's inputs (docs/dds.md, "Resource limits"):
# while `bcurve feed --dds` feeds the daemon's own train (30 km/h from
# 1850 m), dds_pub_inputs publishes 300,000 TrainData samples of 300,000
# other trains (each a new instance; unfiltered this took the daemon from
# 10 MB to 252 MB), then 100,000 SpeedPosition samples of 100,000 other
# trains as fast as it can (unfiltered they pushed the real feed out).
# The daemon's resident memory stays flat (within 8 MiB: Cyclone's receive
# buffers, allocated in chunks, not per sample), its train-id filter drops
# exactly what was sent, and the real feed keeps being applied: no
# speed_unknown, the odometry accepted in 80 % of the cycles or more.
# The figures (RSS, cycle times from Health) are printed.
# Skipped (exit 77) in sanitizer builds: ASan's quarantine holds freed memory.
# Usage: run-dds-flood-tests.sh BRAKECURVED BCURVE SOURCE_DIR DOMAIN PUB_INPUTS [sanitized]
set -u
D="$1"
BC="$2"
SRC="$3"
DOMAIN="$4"
PUB="$5"
if [ "${6:-}" = sanitized ]; then
  echo "SKIP: resident memory is not the program's in a sanitizer build (ASan quarantine)"
  exit 77
fi
. "$SRC/tests/cli/lib.sh"
scratch_dir
dds_loopback bc-daemon-dds-flood

N_TD=300000
N_SP=100000
demo_dds_conf "$SRC" "$DOMAIN" "$TMP/dds.conf"
"$BC" stop --train "$SRC/sim-feeds/trains/korail-7600-20flat.json" --v0-kmh 30 --brake emergency \
  --trace "$TMP/k30.csv" > /dev/null

rss_kb() { sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\) kB/\1/p' "/proc/$1/status"; }

"$D" --config "$TMP/dds.conf" --record "$TMP/rec.jsonl" --cycles 100000 > "$TMP/d.out" 2> "$TMP/d.err" &
d_pid=$!
pids+=($d_pid)
"$BC" feed "$TMP/k30.csv" --dds --train-id demo --domain "$DOMAIN" --cruise-s 600 --start-m 1850 \
  > "$TMP/feed.out" 2> "$TMP/feed.err" &
pids+=($!)
"$BC" watch --train-id demo --domain "$DOMAIN" --json > "$TMP/watch.jsonl" 2> "$TMP/watch.err" &
w_pid=$!
pids+=($w_pid)
for _ in $(seq 600); do [ -s "$TMP/rec.jsonl" ] && break; sleep 0.1; done
sleep 3
r0=$(rss_kb "$d_pid")
c0=$(grep -c '"topic":"SupervisionLimits"' "$TMP/rec.jsonl")
t0=$(date +%s.%N)
"$PUB" --domain "$DOMAIN" --train-id demo --flood-train-data "$N_TD" > "$TMP/f1.out" 2> "$TMP/f1.err"
rc1=$?
t1=$(date +%s.%N)
r1=$(rss_kb "$d_pid")
"$PUB" --domain "$DOMAIN" --train-id demo --flood-odometry "$N_SP" > "$TMP/f2.out" 2> "$TMP/f2.err"
rc2=$?
t2=$(date +%s.%N)
sleep 1
r2=$(rss_kb "$d_pid")
c2=$(grep -c '"topic":"SupervisionLimits"' "$TMP/rec.jsonl")
kill -INT "$d_pid"
wait "$d_pid"
rc=$?
kill "$w_pid" 2> /dev/null

[ "$rc1" -eq 0 ] && [ "$rc2" -eq 0 ] && ok "flooded $N_TD TrainData in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s and $N_SP SpeedPosition in $(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.1f", b - a }') s" \
  || bad "flood publisher: $rc1 $rc2 $(cat "$TMP/f1.err" "$TMP/f2.err")"
[ "$rc" -eq 0 ] && ok "daemon stopped normally (exit 0)" || bad "daemon exit $rc: $(cat "$TMP/d.err")"
echo "# RSS: ${r0} kB before, ${r1} kB after the TrainData flood, ${r2} kB after the odometry flood"
awk -v a="$r0" -v b="$r2" 'BEGIN { exit !(a > 0 && b - a <= 8192) }' \
  && ok "resident memory flat: ${r0} -> ${r2} kB (limit +8 MiB)" || bad "resident memory grew: ${r0} -> ${r1} -> ${r2} kB"
dropped=$(sed -n 's/.*DDS: \([0-9]*\) samples of other trains dropped.*/\1/p' "$TMP/d.err")
# TrainData is reliable: every sample arrives; SpeedPosition best effort:
# loopback may lose some under load, never add
awk -v n="${dropped:-0}" -v td="$N_TD" -v sp="$N_SP" 'BEGIN { exit !(n >= td && n <= td + sp) }' \
  && ok "the train-id filter dropped $dropped of the $((N_TD + N_SP)) foreign samples (all $N_TD reliable ones)" \
  || bad "filter dropped '${dropped}', expected $N_TD..$((N_TD + N_SP)): $(cat "$TMP/d.err")"

# the real feed during the floods (the cycles c0 .. c2)
sed -n "$((c0 + 1)),$((c2))p" <(grep '"topic":"SupervisionLimits"' "$TMP/rec.jsonl") > "$TMP/during.jsonl"
n_during=$(wc -l < "$TMP/during.jsonl")
n_unknown=$(grep -c '"safe_reason":"speed_unknown"' "$TMP/during.jsonl")
[ "$n_during" -gt 50 ] && [ "$n_unknown" -eq 0 ] \
  && ok "no speed_unknown in the $n_during cycles of the floods" || bad "$n_unknown of $n_during cycles speed_unknown"
h=$(grep '"topic":"Health"' "$TMP/rec.jsonl" | tail -n 1)
acc=$(echo "$h" | grep -o '"speed_position":{"accepted":[0-9]*' | grep -o '[0-9]*$')
last=$(echo "$h" | sed -n 's/.*"last_cycle":\([0-9]*\).*/\1/p')
awk -v a="${acc:-0}" -v c="${last:-0}" 'BEGIN { exit !(c > 0 && a >= 0.8 * c) }' \
  && ok "the real odometry applied in $acc of $last cycles" || bad "odometry accepted ${acc:-?} of ${last:-?} cycles"
case "$h" in
  *'"train_data":{"accepted":0'[,}]*) ok "no foreign TrainData applied or counted: $(echo "$h" | grep -o '"train_data":{[^}]*}')" ;;
  *) bad "train data: $h" ;;
esac
# the cycle times the daemon measured (Health, per statistics window): figures only
grep '"topic":"Health"' "$TMP/watch.jsonl" | grep -o '"cycle_time_max_us":[0-9]*' | cut -d: -f2 | sort -n \
  | awk '{ v[NR] = $1 } END { if (NR) printf "# cycle_time_max_us over %d Health windows: median %d, max %d\n", NR, v[int((NR + 1) / 2)], v[NR] }'
finish
