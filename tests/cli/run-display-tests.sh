#!/usr/bin/env bash
# Command-line contract of `bcurve display` (docs/display.md) without a
# browser: options and exit codes, the page's files and nothing else over
# HTTP, the event stream of a played daemon record (events named by topic,
# data one JSON line of that topic, the state first for a late joiner, the
# end of the record announced), a bad record line named, and DDS samples of
# another process (tests/dds_pub_limits.c) forwarded. DDS on the loopback
# only, domain DOMAIN, a discovery tag of its own.
# Also the example subscriber (examples/limits_subscriber.c) on the same
# samples, and the subscribe-only display identity of DDS Security.
# Usage: run-display-tests.sh BCURVE BRAKECURVED SOURCE_DIR DDS_PUB_LIMITS DOMAIN EXAMPLE
set -u
BC="$1"
D="$2"
SRC="$3"
PUB="$4"
DOMAIN="$5"
EXAMPLE="$6"
. "$SRC/tests/cli/lib.sh"
scratch_dir
dds_loopback bc-cli_display

error_contract() {
  local n
  n=$(wc -l < "$TMP/err")
  if [ "$n" -eq 1 ] && grep -q "^bcurve" "$TMP/err"; then ok "$1: one-line error"; else bad "$1: stderr has $n lines: $(cat "$TMP/err")"; fi
}

# display_bg OUT ARGS...: start `bcurve display --listen 127.0.0.1:0 ARGS`,
# wait for its address; $url and $disp_pid
display_bg() {
  local out="$1"
  shift
  "$BC" display --listen 127.0.0.1:0 "$@" > "$out" 2> "$out.err" &
  disp_pid=$!
  pids+=("$disp_pid")
  url=""
  for _ in $(seq 100); do
    url=$(sed -n 's/^bcurve display: \(http:.*\)$/\1/p' "$out")
    [ -n "$url" ] && break
    sleep 0.1
  done
}

# --- help and registration
expect_exit 0 "bcurve --help" "$BC" --help
grep -q "^  display " "$TMP/out" && ok "help lists display" || bad "help lists display"
expect_exit 0 "display --help" "$BC" display --help
missing=""
for opt in --train-id --domain --listen --record --rate --web-dir --timeout-s --security --help 127.0.0.1:8080 /events CYCLONEDDS_URI; do
  grep -q -- "$opt" "$TMP/out" || missing="$missing $opt"
done
[ -z "$missing" ] && ok "display --help documents every option and the default address" || bad "display --help lacks$missing"

# --- usage errors: exit 2, one line
for args in "" "--domain 1" "--train-id t --listen nowhere" "--train-id t --listen 127.0.0.1" \
  "--train-id t --listen 127.0.0.1:70000" "--train-id t --listen host.example:80" "--train-id t --rate 2" \
  "--record x --rate 0" "--record x --domain 3" "--train-id t --bogus" "--train-id 0123456789012345678901234567890123" \
  "--train-id t --timeout-s 0"; do
  # shellcheck disable=SC2086
  expect_exit 2 "display $args" "$BC" display $args
  error_contract "display $args"
done

# --- files that cannot be used: exit 1, named
expect_exit 1 "display --record missing" "$BC" display --record "$TMP/none.jsonl" --listen 127.0.0.1:0 --timeout-s 2
grep -q "$TMP/none.jsonl" "$TMP/err" && ok "missing record named" || bad "missing record: $(cat "$TMP/err")"
expect_exit 1 "display --web-dir without a page" "$BC" display --train-id t --web-dir "$TMP" --listen 127.0.0.1:0 --timeout-s 2
grep -q "$TMP: no page there" "$TMP/err" && ok "web folder without index.html named" || bad "web dir: $(cat "$TMP/err")"

# --- a record: the first 20 s of the demo as fast as possible
awk '{ t = substr($1, 2, 17) + 0; if (t < 1700000020.0) print }' "$SRC/sim-feeds/demo/demo.candump" > "$TMP/short.candump"
expect_exit 0 "daemon record of 20 s" "$D" --config "$SRC/sim-feeds/demo/demo.conf" --replay "$TMP/short.candump" \
  --as-fast-as-possible --record "$TMP/rec.jsonl" --no-dds
display_bg "$TMP/d1" --record "$TMP/rec.jsonl" --rate 10 --timeout-s 8
[ -n "$url" ] && ok "listening: $url" || bad "no address printed: $(cat "$TMP/d1.err")"
case "$url" in http://127.0.0.1:*/) ok "on the loopback address asked for" ;; *) bad "address $url" ;; esac
port=${url#http://127.0.0.1:}
port=${port%/}
expect_exit 1 "a second display on the same port" "$BC" display --record "$TMP/rec.jsonl" --listen "127.0.0.1:$port" --timeout-s 1
grep -q "cannot listen on 127.0.0.1:$port" "$TMP/err" && ok "the address in use named" || bad "address in use: $(cat "$TMP/err")"
code=$(curl -s -o "$TMP/index" -w '%{http_code} %{content_type}' "$url")
[ "$code" = "200 text/html; charset=utf-8" ] && grep -q "DMI view" "$TMP/index" && ok "/ serves the page" || bad "/: $code"
for f in display.js svg.js dmi.js engineering.js display.css; do
  cmp -s <(curl -s "$url$f") "$SRC/web/$f" && ok "/$f is web/$f" || bad "/$f differs from web/$f"
done
code=$(curl -s -o /dev/null -w '%{http_code}' "${url}nope")
[ "$code" = 404 ] && ok "an unknown path: 404" || bad "unknown path: $code"
code=$(curl -s --path-as-is -o /dev/null -w '%{http_code}' "${url}../CMakeLists.txt")
[ "$code" = 404 ] && ok "no file outside the page's list (../): 404" || bad "path traversal: $code"
code=$(curl -s -o /dev/null -X POST -w '%{http_code}' "$url")
[ "$code" = 405 ] && ok "POST: 405" || bad "POST: $code"
curl -sN --max-time 4 "${url}events" > "$TMP/events" 2> /dev/null
python3 - "$TMP/events" "$TMP/rec.jsonl" > "$TMP/check" 2>&1 << 'PY'
import json, sys
ev, data, events = None, None, []
for line in open(sys.argv[1]):
    line = line.rstrip("\n")
    if line.startswith("event: "):
        ev = line[7:]
    elif line.startswith("data: "):
        events.append((ev, json.loads(line[6:])))
rec = [json.loads(l) for l in open(sys.argv[2])]
names = [e for e, _ in events]
assert all(d["topic"] == e for e, d in events), "an event's data is not of its topic"
assert names[0] in ("BrakingCurves", "TrackProfile"), "state first: " + names[0]
assert "TrackProfile" in names[:3] and "BrakingCurves" in names[:3], names[:5]
cycles = [d["cycle"] for e, d in events if e == "SupervisionLimits"]
assert cycles == sorted(cycles) and len(set(cycles)) == len(cycles), "limits out of order"
last = [r for r in rec if r["topic"] == "SupervisionLimits"][-1]
assert cycles[-1] == last["cycle"], "last cycle %d, record's %d" % (cycles[-1], last["cycle"])
got = [d for e, d in events if e == "SupervisionLimits"][-1]
assert got == last, "the last limits differ from the record's line"
ended = [d for e, d in events if e == "display" and d["ended"]]
assert ended and ended[-1]["source"] == "record", "no end of record announced"
print("events", len(events), "limits", len(cycles))
PY
[ $? -eq 0 ] && ok "record events: named by topic, state first, limits in order, the record's last line, end announced ($(cat "$TMP/check"))" \
  || bad "record events: $(cat "$TMP/check")"
wait "$disp_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "--timeout-s ends the display: exit 0" || bad "display exit $rc: $(cat "$TMP/d1.err")"
grep -q "played" "$TMP/d1.err" && ok "the end of the record reported" || bad "no end message: $(cat "$TMP/d1.err")"

# --- a bad record line: exit 1, FILE:LINE
{ head -n 3 "$TMP/rec.jsonl"; echo '{"topic":"SupervisionLimits","cycle":9}'; } > "$TMP/badrec.jsonl"
expect_exit 1 "record with a line without time_ns" "$BC" display --record "$TMP/badrec.jsonl" --rate 100 --listen 127.0.0.1:0 --timeout-s 5
grep -q "badrec.jsonl:4: not a record line" "$TMP/err" && ok "bad record line named with its number" || bad "bad line: $(cat "$TMP/err")"

# --- DDS: limits and curves of another process, forwarded with the layout-2 fields
display_bg "$TMP/d2" --train-id tr-d --domain "$DOMAIN" --timeout-s 15
timeout 15 "$EXAMPLE" "$DOMAIN" tr-d 3 > "$TMP/example" 2>&1 &
ex_pid=$!
curl -sN --max-time 8 "${url}events" > "$TMP/ddsev" 2> /dev/null &
curl_pid=$!
pids+=("$curl_pid")
sleep 1
expect_exit 0 "publisher: 3 limits and curves" "$PUB" --domain "$DOMAIN" --train-id tr-d --wait-readers 2 --curves normal indication warning
wait "$curl_pid"
grep -q '^event: BrakingCurves$' "$TMP/ddsev" && ok "DDS BrakingCurves forwarded" || bad "no curves event: $(head -c 300 "$TMP/ddsev")"
n=$(grep -c '^event: SupervisionLimits$' "$TMP/ddsev")
[ "$n" -eq 3 ] && ok "3 DDS limits forwarded" || bad "$n limits events"
grep '^data: {"topic":"SupervisionLimits"' "$TMP/ddsev" | tail -n 1 | grep -q '"cycle":3,.*"status":"warning".*"d_est_front_m":300.0,"d_min_safe_front_m":295.0,"d_max_safe_front_m":304.0,"target_location_m":2000.0' \
  && ok "limits with front, interval and target location" || bad "limits data: $(grep '^data: {"topic":"SupervisionLimits"' "$TMP/ddsev" | tail -n 1)"
grep -q '"topic":"display","source":"dds"' "$TMP/ddsev" && ok "heartbeats name the DDS source" || bad "no dds heartbeat"
wait "$ex_pid"
rc=$?
ex3="tr-d cycle 3: warning TSM V 100.0 km/h P 105.0 EBI 117.0 target 1700 m at 2000 m front 300.0 m [295.0 .. 304.0] EB no SB no TCO no"
[ "$rc" -eq 0 ] && [ "$(wc -l < "$TMP/example")" -eq 3 ] && grep -qxF "$ex3" "$TMP/example" \
  && ok "examples/limits_subscriber prints the 3 limits" || bad "example subscriber: exit $rc: $(cat "$TMP/example")"
kill "$disp_pid" 2> /dev/null
wait "$disp_pid"
rc=$?
[ "$rc" -eq 0 ] && ok "SIGTERM ends the display: exit 0" || bad "display exit $rc after SIGTERM"

# --- DDS Security: the subscribe-only display identity of the test PKI
# (scripts/make-test-pki, docs/security.md) gets what the daemon identity
# publishes, on domain DOMAIN+1; with --record, --security is refused
D2=$((DOMAIN + 1))
if command -v openssl > /dev/null && "$SRC/scripts/make-test-pki" "$TMP/pki" --domains "$D2-$D2" > /dev/null 2> "$TMP/pki.err"; then
  display_bg "$TMP/d3" --train-id tr-s --domain "$D2" --security "$TMP/pki/display" --timeout-s 20
  [ -n "$url" ] && ok "secured display listening" || bad "secured display: $(cat "$TMP/d3.err")"
  curl -sN --max-time 8 "${url}events" > "$TMP/secev" 2> /dev/null &
  curl_pid=$!
  pids+=("$curl_pid")
  sleep 1
  expect_exit 0 "daemon identity publishes 2 limits" "$PUB" --domain "$D2" --train-id tr-s --security "$TMP/pki/daemon" normal warning
  wait "$curl_pid"
  n=$(grep -c '^event: SupervisionLimits$' "$TMP/secev")
  [ "$n" -eq 2 ] && ok "the display identity receives the daemon identity's limits" || bad "secured: $n limits events; $(cat "$TMP/d3.err")"
  kill "$disp_pid" 2> /dev/null
  wait "$disp_pid" 2> /dev/null
else
  bad "make-test-pki: $(cat "$TMP/pki.err")"
fi
expect_exit 2 "display --record with --security" "$BC" display --record "$TMP/rec.jsonl" --security "$TMP/pki/display"
error_contract "display --record with --security"

finish
