#!/usr/bin/env bash
# Command-line contract of `bcurve watch` (docs/dds.md): options, exit
# codes, and the SupervisionLimits / Health samples another process
# publishes (tests/dds_pub_limits.c) printed one line each, in order, as
# text and as JSON. DDS on the loopback interface only (CYCLONEDDS_URI
# below), on domains BASE .. BASE+8 that no other test uses, with a discovery
# tag of its own.
# Usage: run-watch-tests.sh BCURVE DDS_PUB_LIMITS BASE_DOMAIN
set -u
BC="$1"
PUB="$2"
BASE="$3"
TMP="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT
. "$(dirname "$0")/lib.sh"

dds_loopback bc-cli_watch

# error_contract NAME: one stderr line starting with "bcurve", empty stdout
error_contract() {
  local n
  n=$(wc -l < "$TMP/err")
  if [ "$n" -eq 1 ] && grep -q "^bcurve" "$TMP/err"; then ok "$1: one-line error"; else bad "$1: stderr has $n lines: $(cat "$TMP/err")"; fi
  if [ ! -s "$TMP/out" ]; then ok "$1: nothing on stdout"; else bad "$1: stdout not empty"; fi
}

# line FILE N: the N-th line of FILE
line() { sed -n "${2}p" "$1"; }

# watch_bg OUT ARGS...: start `bcurve watch ARGS` in the background, stdout
# to OUT, stderr to OUT.err; its pid in $watch_pid
watch_bg() {
  local out="$1"
  shift
  "$BC" watch "$@" > "$out" 2> "$out.err" &
  watch_pid=$!
  pids+=("$watch_pid")
}

# --- help and registration
expect_exit 0 "bcurve --help" "$BC" --help
grep -q "^  watch " "$TMP/out" && ok "help lists watch" || bad "help lists watch"
expect_exit 0 "watch --help" "$BC" watch --help
missing=""
for opt in --train-id --domain --json --curves --count --timeout-s --help CYCLONEDDS_URI; do
  grep -q -- "$opt" "$TMP/out" || missing="$missing $opt"
done
[ -z "$missing" ] && ok "watch --help documents every option" || bad "watch --help lacks$missing"

# --- usage errors: exit 2, one line, nothing on stdout
i=0
for args in "--domain 231" "--domain x" "--domain 1.5" "--domain" "--count 0" "--count 2.5" \
  "--timeout-s 0" "--timeout-s -1" "--bogus" "--train-id 0123456789012345678901234567890123" \
  "--count 1 --count 2" "--domain 1 --domain 2" "extra"; do
  i=$((i + 1))
  # shellcheck disable=SC2086
  expect_exit 2 "watch $args" "$BC" watch $args
  error_contract "watch $args"
done
expect_exit 2 "watch --train-id ''" "$BC" watch --train-id ""
error_contract "watch --train-id ''"

# --- nothing published: the timeout ends the watch
expect_exit 0 "timeout without --count" "$BC" watch --domain "$BASE" --timeout-s 0.5
[ ! -s "$TMP/out" ] && ok "timeout without --count: no output" || bad "timeout without --count printed: $(cat "$TMP/out")"
expect_exit 1 "timeout before --count" "$BC" watch --domain "$BASE" --count 1 --timeout-s 0.5
grep -q "timed out after 0.5 s with 0 of 1 samples" "$TMP/err" && ok "timeout before --count: message" || bad "timeout message: $(cat "$TMP/err")"

# --- JSON: five statuses from another process, in order
D=$((BASE + 1))
watch_bg "$TMP/json" --json --count 5 --train-id tr-1 --domain "$D" --timeout-s 30
expect_exit 0 "publisher: 5 limits" "$PUB" --domain "$D" --train-id tr-1 normal indication overspeed warning intervention
wait "$watch_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "json watch: exit 0 after --count 5" || bad "json watch: exit $rc: $(cat "$TMP/json.err")"
[ "$(wc -l < "$TMP/json")" -eq 5 ] && ok "json watch: 5 lines" || bad "json watch: $(wc -l < "$TMP/json") lines"
got=$(grep -o '"status":"[a-z]*"' "$TMP/json" | cut -d'"' -f4 | tr '\n' ' ')
[ "$got" = "normal indication overspeed warning intervention " ] && ok "json watch: statuses in order" || bad "json watch statuses: $got"
got=$(grep -o '"cycle":[0-9]*' "$TMP/json" | cut -d: -f2 | tr '\n' ' ')
[ "$got" = "1 2 3 4 5 " ] && ok "json watch: cycles in order" || bad "json watch cycles: $got"
l5=$(line "$TMP/json" 5)
case "$l5" in
  '{"topic":"SupervisionLimits","train_id":"tr-1","cycle":5,'*) ok "json watch: topic and train first" ;;
  *) bad "json line: $l5" ;;
esac
echo "$l5" | grep -q '"monitoring":"TSM"' && echo "$l5" | grep -q '"eb":true' && echo "$l5" | grep -q '"tco":true' \
  && ok "json watch: monitoring and commands" || bad "json commands: $l5"
echo "$l5" | grep -q '"v_release_mps":null' && ok "json watch: NaN as null" || bad "json NaN: $l5"
echo "$l5" | grep -q '"target_distance_m":1500' && ok "json watch: SI target distance" || bad "json distance: $l5"
if command -v python3 > /dev/null; then
  python3 -c 'import json,sys; [json.loads(l) for l in open(sys.argv[1])]' "$TMP/json" \
    && ok "json watch: every line is one JSON object" || bad "json watch: invalid JSON"
else
  echo "# SKIP: python3 not found: JSON lines not parsed"
fi

# --- text: km/h, target distance, commands
D=$((BASE + 2))
watch_bg "$TMP/text" --count 3 --train-id tr-2 --domain "$D" --timeout-s 30
expect_exit 0 "publisher: 3 limits" "$PUB" --domain "$D" --train-id tr-2 normal warning intervention
wait "$watch_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "text watch: exit 0" || bad "text watch: exit $rc: $(cat "$TMP/text.err")"
# cycle c: permitted 120 - 5c km/h, EBI permitted + 12, target 2000 - 100c m, V 100 km/h
expect1="limits tr-2 cycle 1: normal CSM, V 100.0 km/h, permitted 115.0 km/h, EBI 127.0 km/h, target 1900.0 m, commands: none"
expect2="limits tr-2 cycle 2: warning TSM, V 100.0 km/h, permitted 110.0 km/h, EBI 122.0 km/h, target 1800.0 m, commands: warning"
expect3="limits tr-2 cycle 3: intervention TSM, V 100.0 km/h, permitted 105.0 km/h, EBI 117.0 km/h, target 1700.0 m, commands: TCO EB"
n=1
for e in "$expect1" "$expect2" "$expect3"; do
  [ "$(line "$TMP/text" $n)" = "$e" ] && ok "text watch: line $n" || bad "text line $n: '$(line "$TMP/text" $n)', expected '$e'"
  n=$((n + 1))
done

# --- another train's samples are not printed
D=$((BASE + 3))
watch_bg "$TMP/other" --count 1 --train-id tr-A --domain "$D" --timeout-s 3
expect_exit 0 "publisher: train tr-B" "$PUB" --domain "$D" --train-id tr-B normal
wait "$watch_pid"
rc=$?
[ "$rc" -eq 1 ] && [ ! -s "$TMP/other" ] && ok "train filter: tr-B not shown to a tr-A watch" || bad "train filter: exit $rc, out: $(cat "$TMP/other")"

# --- late joiner: the publisher wrote before the watch started; transient-local
# keep-last 1 gives the watch the last sample only
D=$((BASE + 4))
"$PUB" --domain "$D" --train-id tr-3 --wait-readers 0 --linger-s 30 normal indication warning > "$TMP/pub" 2>&1 &
pub_pid=$!
pids+=("$pub_pid")
for _ in $(seq 100); do grep -q published "$TMP/pub" && break; sleep 0.1; done
grep -q "published 3" "$TMP/pub" && ok "late joiner: publisher done" || bad "late joiner publisher: $(cat "$TMP/pub")"
expect_exit 1 "late joiner: 1 of 2 samples" "$BC" watch --json --count 2 --domain "$D" --timeout-s 3
[ "$(wc -l < "$TMP/out")" -eq 1 ] && grep -q '"cycle":3,.*"status":"warning"' "$TMP/out" \
  && ok "late joiner: gets the last sample (cycle 3), only it" || bad "late joiner: $(cat "$TMP/out")"
kill "$pub_pid" 2> /dev/null
wait "$pub_pid" 2> /dev/null

# --- health lines
D=$((BASE + 5))
watch_bg "$TMP/health" --count 2 --train-id tr-4 --domain "$D" --timeout-s 30
expect_exit 0 "publisher: limits and health" "$PUB" --domain "$D" --train-id tr-4 --health normal
wait "$watch_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "health watch: exit 0" || bad "health watch: exit $rc: $(cat "$TMP/health.err")"
grep -q "^limits tr-4 cycle 1: normal" "$TMP/health" && ok "health watch: the limits line" || bad "health watch: no limits line: $(cat "$TMP/health")"
eh="health tr-4 cycle 1: cycle time 80/120/300/450 us (min/median/p99/max of 1), 0 overruns, ages speed_position 40 ms brake_pipe - train_data - movement_authority - can -, rejected 3 (stale 1, nan 2)"
grep -qxF "$eh" "$TMP/health" && ok "health watch: the health line" || bad "health line: $(grep '^health' "$TMP/health"), expected '$eh'"

# --- --curves: the BrakingCurves sample too, as text and JSON
D=$((BASE + 6))
watch_bg "$TMP/curves" --curves --count 2 --train-id tr-5 --domain "$D" --timeout-s 30
expect_exit 0 "publisher: limits and curves" "$PUB" --domain "$D" --train-id tr-5 --curves normal
wait "$watch_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "curves watch: exit 0" || bad "curves watch: exit $rc: $(cat "$TMP/curves.err")"
grep -qxF "curves tr-5 version 1 cycle 1: 1 targets, confidence 99.9 %" "$TMP/curves" && ok "curves watch: the header line" || bad "curves header: $(cat "$TMP/curves")"
grep -qxF "  target 0 eoa_svl at 2000.0 m, V_target 0.0 km/h, 3 points (V km/h: EBD EBI SBD SBI W P I m)" "$TMP/curves" \
  && ok "curves watch: the target line" || bad "curves target: $(cat "$TMP/curves")"
# point 1: 10 m/s = 36 km/h, EBD 100 m, the others +5 m each; point 0: SBD, SBI NaN
grep -qxF "    36.0: 100.0 105.0 110.0 115.0 120.0 125.0 130.0" "$TMP/curves" && grep -qxF "    0.0: 0.0 5.0 - - 20.0 25.0 30.0" "$TMP/curves" \
  && ok "curves watch: the points in m, NaN as -" || bad "curves points: $(cat "$TMP/curves")"
D=$((BASE + 7))
watch_bg "$TMP/curvesj" --curves --json --count 2 --train-id tr-6 --domain "$D" --timeout-s 30
expect_exit 0 "publisher: limits and curves (json)" "$PUB" --domain "$D" --train-id tr-6 --curves normal
wait "$watch_pid"
cj=$(grep '"topic":"BrakingCurves"' "$TMP/curvesj")
echo "$cj" | grep -q '"targets":\[{"kind":"eoa_svl","location_m":2000.0' && echo "$cj" | grep -q '"v_mps":10.0,"ebd_m":100.0,"ebi_m":105.0,"sbd_m":110.0' \
  && ok "curves watch --json: targets and points under their IDL names" || bad "curves json: $cj"
lj=$(grep '"topic":"SupervisionLimits"' "$TMP/curvesj")
echo "$lj" | grep -q '"d_est_front_m":100.0,"d_min_safe_front_m":95.0,"d_max_safe_front_m":104.0,"target_location_m":2000.0' \
  && ok "json watch: front, confidence interval and target location (layout 2)" || bad "limits json: $lj"
watch_bg "$TMP/nocurves" --count 2 --train-id tr-7 --domain "$((BASE + 8))" --timeout-s 3
"$PUB" --domain "$((BASE + 8))" --train-id tr-7 --wait-readers 0 --linger-s 2 --curves normal > /dev/null 2>&1
wait "$watch_pid"
! grep -q "^curves" "$TMP/nocurves" && ok "without --curves no curves are printed" || bad "curves printed without --curves"

finish
