#!/usr/bin/env bash
# brakecurved's smaller defects (issue 11) and its start and exit lines:
#   - a replay of /dev/zero, of an empty file and of a text that is not a
#     candump log fails at once (exit 1) with a message naming the file;
#   - --cycles must be a positive whole number (-5 ran forever);
#   - a quote, a backslash and a control character in the train id leave
#     every record line valid JSON (checked with python's parser) and the
#     id intact;
#   - a DDS domain Cyclone DDS refuses (231) is a configuration error;
#   - a loop stalled 1.5 s (SIGSTOP) in a real-time run counts an overrun
#     (Health and the exit summary; it showed 0);
#   - the start line names configuration, inputs and DDS domain; the exit
#     summary cycles, overruns, rejected inputs by reason, final status.
# Usage: run-defect-tests.sh BRAKECURVED SOURCE_DIR
set -u
D="$1"
SRC="$(cd "$2" && pwd)"
DEMO="$SRC/sim-feeds/demo"
. "$SRC/tests/cli/lib.sh"
scratch_dir
need_python3 "to parse the records"

replay() { "$D" --config "$DEMO/demo.conf" --replay "$1" --as-fast-as-possible --no-dds "${@:2}"; }

# --- not a CAN log
expect_exit 1 "--replay /dev/zero" timeout 20 "$D" --config "$DEMO/demo.conf" --replay /dev/zero --as-fast-as-possible --no-dds
grep -q "^brakecurved: --replay /dev/zero: not a CAN log: no frame in it (/dev/zero:32: line longer than 511 characters" "$TMP/err" && ok "/dev/zero named as not a CAN log" || bad "stderr: $(cat "$TMP/err")"
# in real time too, and SIGTERM is not needed to end it
start=$(date +%s%N)
expect_exit 1 "--replay /dev/zero in real time" timeout 20 "$D" --config "$DEMO/demo.conf" --replay /dev/zero --no-dds
el=$((($(date +%s%N) - start) / 1000000))
[ "$el" -lt 10000 ] && ok "real-time /dev/zero ends by itself in $el ms" || bad "took $el ms"
: > "$TMP/empty.candump"
expect_exit 1 "an empty log" replay "$TMP/empty.candump"
grep -q "^brakecurved: --replay $TMP/empty.candump: not a CAN log: no frame in it (the file is empty)" "$TMP/err" && ok "empty log named" || bad "stderr: $(cat "$TMP/err")"
head -c 20000 "$DEMO/demo-scenario.json" > "$TMP/garbage.candump"
expect_exit 1 "a JSON file as log" replay "$TMP/garbage.candump"
grep -q "^brakecurved: --replay $TMP/garbage.candump: not a CAN log: no frame in it ($TMP/garbage.candump:" "$TMP/err" && ok "garbage log named with its line" || bad "stderr: $(cat "$TMP/err")"
grep -q "final status: none (no cycle)\|after [0-9]* cycles" "$TMP/err" && ok "summary still printed" || bad "no summary: $(cat "$TMP/err")"

# --- --cycles
for v in -5 0 abc 5x ""; do
  expect_exit 2 "--cycles '$v'" "$D" --config "$DEMO/demo.conf" --cycles "$v" --no-dds
  grep -q "^brakecurved: --cycles: '$v' is not a positive integer" "$TMP/err" && ok "--cycles '$v' named" || bad "stderr: $(cat "$TMP/err")"
done

# --- the train id in JSON
awk '{ t = substr($1, 2, 17) + 0; if (t < 1700000003.0) print }' "$DEMO/demo.candump" > "$TMP/short.candump"
sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" \
    -e "s|\"../trains/|\"$SRC/sim-feeds/trains/|" -e "s|\"../can/|\"$SRC/sim-feeds/can/|" \
    -e 's|"train_id": "demo"|"train_id": "a\\"b\\\\c\\td"|' "$DEMO/demo.conf" > "$TMP/id.conf"
grep -q 'a\\"b' "$TMP/id.conf" && ok "config with a quote, a backslash and a tab in the train id" || bad "config not rewritten"
expect_exit 0 "replay with that train id" "$D" --config "$TMP/id.conf" --replay "$TMP/short.candump" --as-fast-as-possible --record "$TMP/id.jsonl" --no-dds
python3 - "$TMP/id.jsonl" << 'PY' > "$TMP/py.out" 2>&1 && ok "every record line parses, train_id intact: $(cat "$TMP/py.out")" || bad "record not valid JSON: $(cat "$TMP/py.out")"
import json, sys
n = 0
for line in open(sys.argv[1]):
    r = json.loads(line)
    assert r["train_id"] == 'a"b\\c\td', r["train_id"]
    n += 1
assert n > 30, n
print(n, "lines")
PY

# --- DDS domain bound (Cyclone DDS 0.10 refuses 231 and 232)
sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" -e 's|"domain": 0|"domain": 231|' "$DEMO/demo.conf" > "$TMP/dom.conf"
expect_exit 1 "dds.domain 231" "$D" --config "$TMP/dom.conf" --cycles 1
grep -q "dds.domain" "$TMP/err" && grep -q "231" "$TMP/err" && ok "domain 231 rejected, named: $(cat "$TMP/err")" || bad "stderr: $(cat "$TMP/err")"

# --- overruns: a real-time run stalled 1.5 s
awk '{ t = substr($1, 2, 17) + 0; if (t < 1700000006.0) print }' "$DEMO/demo.candump" > "$TMP/six.candump"
"$D" --config "$DEMO/demo.conf" --replay "$TMP/six.candump" --record "$TMP/rt.jsonl" --no-dds > "$TMP/rt.out" 2> "$TMP/rt.err" &
pid=$!
for _ in $(seq 600); do grep -q '"topic":"Health"' "$TMP/rt.jsonl" 2> /dev/null && break; sleep 0.1; done
kill -STOP "$pid"
sleep 1.5
kill -CONT "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 0 ] && ok "stalled run ended (exit 0)" || bad "exit $rc: $(cat "$TMP/rt.err")"
summary=$(grep '^brakecurved: stopped' "$TMP/rt.err")
ov=$(echo "$summary" | sed -n 's/.*cycles, \([0-9]*\) overruns (\([0-9]*\) deadlines missed).*/\1 \2/p')
# one cycle ran late; 1.5 s at 100 ms is 14 or 15 deadlines missed (the stall's phase)
case "$ov" in "1 14" | "1 15") ok "the stall counted: $ov (overruns, deadlines missed)" ;; *) bad "summary: $summary" ;; esac
grep '"topic":"Health"' "$TMP/rt.jsonl" | tail -n 1 | grep -q '"cycle_overruns":1,' && ok "Health record counts the overrun" || bad "Health: $(grep '"topic":"Health"' "$TMP/rt.jsonl" | tail -n 1)"

# --- start line and summary
head -n 1 "$TMP/rt.err" | grep -q "^brakecurved [0-9.]*: config $DEMO/demo.conf, train demo, cycle 100 ms, real time, inputs: CAN log $TMP/six.candump (DBC .*brakecurve.dbc), DDS: off, state: none, start: supervising$" \
  && ok "start line: $(head -n 1 "$TMP/rt.err")" || bad "start line: $(head -n 1 "$TMP/rt.err")"
awk '{ t = substr($1, 2, 17) + 0; if (NR == 1000 && $3 ~ /^100#/) { split($3, p, "#"); c = substr(p[2], 1, 1); $3 = p[1] "#" ((c == "0") ? "1" : "0") substr(p[2], 2) } print }' "$DEMO/demo.candump" > "$TMP/crc.candump"
expect_exit 0 "replay with a corrupt frame" replay "$TMP/crc.candump"
grep -q "^brakecurved: stopped (end of the log) after 1477 cycles, 0 overruns (0 deadlines missed), cycle times not measured (as fast as possible), rejected inputs: speed_position crc 1, final status: indication (safe reason none)$" "$TMP/err" \
  && ok "summary: $(tail -n 1 "$TMP/err")" || bad "summary: $(cat "$TMP/err")"
finish
