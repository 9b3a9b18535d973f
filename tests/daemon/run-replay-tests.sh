#!/usr/bin/env bash
# brakecurved on the bundled demo (sim-feeds/demo): replay determinism, the
# supervision's status sequence, the safe reaction to stale odometry, corrupt
# frames counted, a real-time run publishing the replay's values.
# Usage: run-replay-tests.sh BRAKECURVED SOURCE_DIR
set -u
D="$1"
SRC="$2"
DEMO="$SRC/sim-feeds/demo"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
. "$SRC/tests/cli/lib.sh"

replay() { # replay LOG OUT [extra args]
  local log="$1" out="$2"
  shift 2
  "$D" --config "$DEMO/demo.conf" --replay "$log" --as-fast-as-possible --record "$out" --no-dds "$@"
}

# --- determinism: two runs, byte-identical records
expect_exit 0 "replay 1" replay "$DEMO/demo.candump" "$TMP/a.jsonl"
expect_exit 0 "replay 2" replay "$DEMO/demo.candump" "$TMP/b.jsonl"
if cmp -s "$TMP/a.jsonl" "$TMP/b.jsonl"; then ok "records byte-identical ($(wc -l < "$TMP/a.jsonl") lines)"; else bad "records differ"; fi
grep -q '"topic":"BrakingCurves"' "$TMP/a.jsonl" && ok "curves recorded" || bad "no BrakingCurves in the record"
grep -q '"topic":"Health"' "$TMP/a.jsonl" && ok "health recorded" || bad "no Health in the record"

# --- what a display draws from (docs/dds.md, TrackProfile and SupervisionLimits layout 2):
# the demo's track (sim-feeds/demo/README.md: 100 km/h from 0 m, 40 km/h from
# 3000 m, -2 per mille from 2000 m to 3500 m, EoA 4500 m, SvL 4550 m), exactly
tp=$(grep -m 1 '"topic":"TrackProfile"' "$TMP/a.jsonl")
echo "$tp" | grep -q '"eoa_m":4500,"svl_m":4550,' && echo "$tp" | grep -q '"gradients":\[{"from_m":0,"permille":0},{"from_m":2000,"permille":-2},{"from_m":3500,"permille":0}\]' \
  && echo "$tp" | grep -q '"mrsp":\[{"from_m":0,"speed_mps":27.777777777777779},{"from_m":3000,"speed_mps":11.111111111111111}\]' \
  && ok "track profile recorded: EoA/SvL, gradients, MRSP of the demo" || bad "track profile: $tp"
[ "$(grep -c '"topic":"TrackProfile"' "$TMP/a.jsonl")" -eq "$(grep -c '"topic":"BrakingCurves"' "$TMP/a.jsonl")" ] \
  && ok "a track profile with every curves change" || bad "track profiles and curves differ in number"
# the confidence interval around the front: every record has min <= front <=
# max (the first, at 0 m, the log's 1 m under and over); the MRDT's location
# is one of the demo's targets (3000 m restriction, 4500 m EoA) or null without one
bad_front=$(grep '"topic":"SupervisionLimits"' "$TMP/a.jsonl" | python3 -c '
import json, sys
n = 0
for l in sys.stdin:
    o = json.loads(l)
    f, lo, hi, t = o["front_m"], o["d_min_safe_front_m"], o["d_max_safe_front_m"], o["target_location_m"]
    if not (lo <= f <= hi) or (t is None) != (o["mrdt_index"] < 0) or (t is not None and t not in (3000, 4500)):
        n += 1
print(n)')
[ "$bad_front" = "0" ] && ok "limits carry min <= front <= max and the MRDT location" || bad "$bad_front limits with a bad front interval or target location"
grep -m 1 '"topic":"SupervisionLimits"' "$TMP/a.jsonl" | grep -q '"front_m":0,.*"d_min_safe_front_m":-1,"d_max_safe_front_m":1,' \
  && ok "first cycle: front 0 m, interval -1 .. 1 m" || bad "first limits: $(grep -m 1 '"topic":"SupervisionLimits"' "$TMP/a.jsonl")"

# --- the demo's status sequence, in order (sim-feeds/demo/README.md)
seq=$(grep '"topic":"SupervisionLimits"' "$TMP/a.jsonl" | sed 's/.*"status":"\([a-z]*\)".*/\1/' | uniq | tr '\n' ' ')
case "$seq" in
  "normal indication overspeed warning intervention "*) ok "status sequence: $seq" ;;
  *) bad "status sequence: $seq" ;;
esac
grep '"status":"intervention"' "$TMP/a.jsonl" | head -n 1 | grep -q '"eb":true' && ok "intervention commands the EB" || bad "intervention without EB"

# --- stale odometry: drop every frame between 50 s and 51.5 s of the log
awk '{ t = substr($1, 2, 17) + 0; if (t < 1700000050.0 || t >= 1700000051.5) print }' "$DEMO/demo.candump" > "$TMP/gap.candump"
expect_exit 0 "replay with a 1.5 s gap" replay "$TMP/gap.candump" "$TMP/gap.jsonl"
n_stale=$(grep -c '"safe_reason":"speed_unknown"' "$TMP/gap.jsonl")
if [ "$n_stale" -ge 9 ] && [ "$n_stale" -le 11 ]; then ok "stale odometry: $n_stale cycles of safe reaction (1.5 s gap - 0.5 s max age)"; else bad "stale odometry: $n_stale safe-reaction cycles"; fi
grep '"safe_reason":"speed_unknown"' "$TMP/gap.jsonl" | grep -q '"eb":false' && bad "safe reaction without EB" || ok "safe reaction commands the EB"
last_status=$(grep '"topic":"SupervisionLimits"' "$TMP/gap.jsonl" | tail -n 1 | sed 's/.*"safe_reason":"\([a-z_]*\)".*/\1/')
[ "$last_status" = "none" ] && ok "supervision resumes after the gap" || bad "still in safe reaction at the end"

# --- a corrupt frame (one payload byte flipped) is rejected by its CRC and counted
awk 'NR == 1000 && $3 ~ /^100#/ { split($3, p, "#"); b = substr(p[2], 1, 1); c = (b == "0") ? "1" : "0"; $3 = p[1] "#" c substr(p[2], 2) } { print }' "$DEMO/demo.candump" > "$TMP/crc.candump"
expect_exit 0 "replay with a corrupt frame" replay "$TMP/crc.candump" "$TMP/crc.jsonl"
grep '"topic":"Health"' "$TMP/crc.jsonl" | tail -n 1 | grep -q '"crc":1' && ok "corrupt frame counted as crc" || bad "crc reject not counted: $(grep '"topic":"Health"' "$TMP/crc.jsonl" | tail -n 1)"

# --- a real-time run of the first 3 s publishes the replay's values
awk '{ t = substr($1, 2, 17) + 0; if (t < 1700000003.0) print }' "$DEMO/demo.candump" > "$TMP/short.candump"
expect_exit 0 "replay 3 s" replay "$TMP/short.candump" "$TMP/fast.jsonl"
expect_exit 0 "real time 3 s" "$D" --config "$DEMO/demo.conf" --replay "$TMP/short.candump" --record "$TMP/rt.jsonl" --no-dds
strip() { grep '"topic":"SupervisionLimits"' "$1" | sed 's/"time_ns":[0-9-]*,//'; }
if [ -s "$TMP/rt.jsonl" ] && diff <(strip "$TMP/fast.jsonl") <(strip "$TMP/rt.jsonl") > /dev/null; then ok "real-time run publishes the replay's values"; else bad "real-time and replay values differ"; fi

# --- wrong arguments and bad configuration
expect_exit 2 "no --config" "$D"
expect_exit 2 "--as-fast-as-possible without --replay" "$D" --config "$DEMO/demo.conf" --as-fast-as-possible
expect_exit 1 "missing config" "$D" --config "$TMP/none.conf"
grep -q "none.conf" "$TMP/err" && ok "missing config named" || bad "missing config not named"
finish
