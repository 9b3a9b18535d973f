#!/usr/bin/env bash
# Restart on the safe side (docs/daemon.md, "Restart on the safe side"), in
# replay as fast as possible:
#   - with the default configuration a start at speed commands the EB
#     (start_up) until the train has been at standstill for 1 s;
#   - a run stopped while the EB was commanded (the issue's restart at 130 s,
#     56 km/h) leaves eb:true in the state file, and the next start stays
#     under EB until standstill even where the configuration allows a start
#     at speed (the demo's);
#   - a train trip stays latched across a restart (state file), ends only at
#     standstill with --acknowledge-trip; a missing state file is named and
#     taken as "EB until standstill", a corrupt one as a latched trip;
#   - the state file is written atomically (valid JSON, no temporary left);
#   - the record is appended, never truncated, one Start line per run, and
#     its times are the replayed log's own (UNIX epoch) timestamps.
# Usage: run-restart-tests.sh BRAKECURVED SOURCE_DIR
set -u
D="$1"
SRC="$(cd "$2" && pwd)"
DEMO="$SRC/sim-feeds/demo"
. "$SRC/tests/cli/lib.sh"
scratch_dir
need_python3 "to parse the records"

# configurations: the demo's (a start at speed allowed) and the default
abs() { sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" \
  -e "s|\"../trains/|\"$SRC/sim-feeds/trains/|" -e "s|\"../can/|\"$SRC/sim-feeds/can/|" \
  -e "s|\"demo.candump\"|\"$DEMO/demo.candump\"|" "$@"; }
abs "$DEMO/demo.conf" > "$TMP/demo.conf"
python3 - "$TMP/demo.conf" "$TMP/default.conf" << 'PY'
import json, sys
c = json.load(open(sys.argv[1]))
del c["restart"]
json.dump(c, open(sys.argv[2], "w"), indent=1)
PY
grep -q standstill_required "$TMP/default.conf" && bad "default config still sets standstill_required" || ok "default configuration: restart.standstill_required left out (true)"

cut_log() { # cut_log FROM_S TO_S OUT: the demo log between two log times
  awk -v a="$1" -v b="$2" '{ t = substr($1, 2, 17) - 1700000000; if (t >= a && t < b) print }' "$DEMO/demo.candump" > "$3"
}
replay() { # replay CONF LOG OUT [args]
  local conf="$1" log="$2" out="$3"
  shift 3
  "$D" --config "$conf" --replay "$log" --as-fast-as-possible --record "$out" --no-dds "$@"
}
# "cycle eb safe_reason v trip" of every limits line of a record
limits() {
  python3 -c '
import json, sys
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r["topic"] == "SupervisionLimits":
        v = r["v_est_mps"]
        print(r["cycle"], "eb" if r["eb"] else "-", r["safe_reason"], "null" if v is None else "%.4f" % v, "trip" if r["trip"] else "-")
' "$1"
}

# --- a start at speed with the default configuration: EB until standstill
cut_log 130 148 "$TMP/at130.candump"
expect_exit 0 "default config, log from 130 s (56 km/h, under EB)" replay "$TMP/default.conf" "$TMP/at130.candump" "$TMP/d130.jsonl"
grep -q "start: EB until standstill" "$TMP/err" && ok "start line: EB until standstill" || bad "start line: $(head -n 1 "$TMP/err")"
limits "$TMP/d130.jsonl" > "$TMP/d130.txt"
# the first cycle without EB, and the first cycle at standstill
first_free=$(awk '$2 == "-" { print $1; exit }' "$TMP/d130.txt")
first_still=$(awk '$4 == "0.0000" { print $1; exit }' "$TMP/d130.txt")
awk -v f="${first_free:-0}" '$1 < f && $2 != "eb" { exit 1 }' "$TMP/d130.txt" && ok "EB every cycle before cycle $first_free" || bad "EB released before cycle $first_free"
awk -v f="${first_free:-0}" '$1 < f && $3 == "none" { exit 1 }' "$TMP/d130.txt" && ok "safe reason never none while held" || bad "safe reason none while under the start-up EB"
grep -q ' start_up ' "$TMP/d130.txt" && ok "safe reason start_up" || bad "no start_up: $(head -n 3 "$TMP/d130.txt")"
# released 1 s (10 cycles of 100 ms) after the standstill began: the rule's confirmation
if [ -n "$first_free" ] && [ -n "$first_still" ] && [ $((first_free - first_still)) -eq 10 ]; then
  ok "released at cycle $first_free, 1 s after standstill (cycle $first_still)"
else
  bad "released at ${first_free:-never}, standstill from ${first_still:-never}"
fi
# the same log with the demo's configuration (start at speed allowed, no state): no start-up EB
expect_exit 0 "demo config, log from 130 s" replay "$TMP/demo.conf" "$TMP/at130.candump" "$TMP/s130.jsonl"
grep -q '"safe_reason":"start_up"' "$TMP/s130.jsonl" && bad "start_up with standstill_required false" || ok "restart.standstill_required false: no start-up EB"
# the whole demo with the default configuration: never at standstill before
# its EB brings it there, so the EB is commanded from the first cycle on
expect_exit 0 "default config, the whole demo" replay "$TMP/default.conf" "$DEMO/demo.candump" "$TMP/dall.jsonl"
limits "$TMP/dall.jsonl" > "$TMP/dall.txt"
n_free_moving=$(awk '$2 == "-" && $4 != "0.0000" && $4 != "null"' "$TMP/dall.txt" | wc -l)
[ "$n_free_moving" -eq 0 ] && ok "never released while moving" || bad "$n_free_moving cycles without EB while moving"

# --- the issue's restart: stopped under EB, restarted at 130 s
expect_exit 0 "demo with a state file, stopped at cycle 1250 (under EB)" replay "$TMP/demo.conf" "$DEMO/demo.candump" "$TMP/r1.jsonl" --state "$TMP/st" --cycles 1250
grep -q "state file $TMP/st missing" "$TMP/err" && ok "first start: the missing state file named" || bad "stderr: $(cat "$TMP/err")"
python3 -c 'import json,sys; s = json.load(open(sys.argv[1])); sys.exit(0 if s["eb"] is True and s["trip"] is False and s["format"] == "brakecurve-daemon-state/1" else 1)' "$TMP/st" \
  && ok "state file: eb true, no trip" || bad "state file: $(cat "$TMP/st")"
[ -e "$TMP/st.tmp" ] && bad "temporary state file left behind" || ok "no temporary left (renamed into place)"
expect_exit 0 "restart at 130 s with that state" replay "$TMP/demo.conf" "$TMP/at130.candump" "$TMP/r2.jsonl" --state "$TMP/st"
grep -q "state: restored" "$TMP/err" && ok "start line: state restored" || bad "start line: $(head -n 1 "$TMP/err")"
limits "$TMP/r2.jsonl" > "$TMP/r2.txt"
free2=$(awk '$2 == "-" { print $1; exit }' "$TMP/r2.txt")
[ "$free2" = "$first_free" ] && ok "EB kept until standstill although the configuration allows a start at speed" || bad "released at cycle ${free2:-never}, expected $first_free"
python3 -c 'import json,sys; s = json.load(open(sys.argv[1])); sys.exit(0 if s["eb"] is False else 1)' "$TMP/st" \
  && ok "state file after the standstill: eb false" || bad "state file: $(cat "$TMP/st")"

# --- a train trip survives a restart
python3 - "$DEMO/demo-scenario.json" "$TMP/trip-scenario.json" << 'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["track"]["target"] = {"kind": "eoa_svl", "eoa_m": 2900.0, "svl_m": 2950.0}
json.dump(s, open(sys.argv[2], "w"), indent=1)
PY
sed -e "s|\"$DEMO/demo-scenario.json\"|\"$TMP/trip-scenario.json\"|" "$TMP/demo.conf" > "$TMP/trip.conf"
expect_exit 0 "EoA at 2900 m: the train stops beyond it" replay "$TMP/trip.conf" "$DEMO/demo.candump" "$TMP/t1.jsonl" --state "$TMP/tst"
limits "$TMP/t1.jsonl" > "$TMP/t1.txt"
grep -q ' trip$' "$TMP/t1.txt" && ok "tripped" || bad "no trip in the record"
python3 -c 'import json,sys; sys.exit(0 if json.load(open(sys.argv[1]))["trip"] is True else 1)' "$TMP/tst" && ok "state file: trip true" || bad "state file: $(cat "$TMP/tst")"
# restarted with the demo's MA (EoA 4500 m: the trip condition no longer
# holds) 6 s before the standstill
cut_log 140 148 "$TMP/late.candump"
expect_exit 0 "restart with the demo's MA" replay "$TMP/demo.conf" "$TMP/late.candump" "$TMP/t2.jsonl" --state "$TMP/tst"
limits "$TMP/t2.jsonl" > "$TMP/t2.txt"
awk '$5 != "trip" || $2 != "eb" { exit 1 }' "$TMP/t2.txt" && ok "trip latched again: EB every cycle, also at standstill" || bad "trip not restored: $(head -n 2 "$TMP/t2.txt")"
expect_exit 0 "the same without the state file" replay "$TMP/demo.conf" "$TMP/late.candump" "$TMP/t3.jsonl"
grep -q '"trip":true' "$TMP/t3.jsonl" && bad "trip without state file" || ok "without the state file no trip (the state file keeps it)"
expect_exit 0 "restart with --acknowledge-trip" replay "$TMP/demo.conf" "$TMP/late.candump" "$TMP/t4.jsonl" --state "$TMP/tst" --acknowledge-trip
limits "$TMP/t4.jsonl" > "$TMP/t4.txt"
# the trip holds while moving and ends in the first cycle at standstill
end_trip=$(awk '$5 == "-" { print $1; exit }' "$TMP/t4.txt")
still=$(awk '$4 == "0.0000" { print $1; exit }' "$TMP/t4.txt")
awk -v e="${end_trip:-0}" '$1 < e && $5 != "trip" { exit 1 }' "$TMP/t4.txt" && [ -n "$end_trip" ] && [ "$end_trip" = "$still" ] \
  && ok "acknowledged: the trip holds while moving, ends at standstill (cycle $end_trip)" || bad "trip ended at ${end_trip:-never}, standstill at ${still:-never}"
python3 -c 'import json,sys; sys.exit(0 if json.load(open(sys.argv[1]))["trip"] is False else 1)' "$TMP/tst" && ok "state file: trip false" || bad "state file: $(cat "$TMP/tst")"
cut_log 146 148 "$TMP/still.candump"
# corrupt: named, a trip assumed
echo '{"format":"brakecurve-daemon-state/1","train_id":"demo","trip":tru' > "$TMP/bad"
expect_exit 0 "a corrupt state file" replay "$TMP/demo.conf" "$TMP/still.candump" "$TMP/c.jsonl" --state "$TMP/bad"
grep -q "state file $TMP/bad corrupt (not JSON" "$TMP/err" && ok "corrupt state file named" || bad "stderr: $(cat "$TMP/err")"
grep '"topic":"SupervisionLimits"' "$TMP/c.jsonl" | head -n 1 | grep -q '"trip":true' && ok "corrupt: a trip assumed" || bad "corrupt: no trip"
echo '{"format":"brakecurve-daemon-state/1","train_id":"other","trip":false,"eb":false,"ma_source":"config","time_ns":0}' > "$TMP/other"
expect_exit 0 "another train's state file" replay "$TMP/demo.conf" "$TMP/still.candump" "$TMP/o.jsonl" --state "$TMP/other"
grep -q 'corrupt ("train_id" is not "demo")' "$TMP/err" && ok "another train's state named" || bad "stderr: $(cat "$TMP/err")"
expect_exit 1 "a state file that cannot be written" replay "$TMP/demo.conf" "$TMP/still.candump" "$TMP/w.jsonl" --state "$TMP/no/such/dir/st"
grep -q "state file $TMP/no/such/dir/st: cannot write it" "$TMP/err" && ok "unwritable state file named" || bad "stderr: $(cat "$TMP/err")"

# --- the record: appended, one Start line per run, log time
cut_log 0 3 "$TMP/short.candump"
expect_exit 0 "run 1 into a record" replay "$TMP/demo.conf" "$TMP/short.candump" "$TMP/app.jsonl"
cp "$TMP/app.jsonl" "$TMP/first.jsonl"
expect_exit 0 "run 2 into the same record" replay "$TMP/demo.conf" "$TMP/short.candump" "$TMP/app.jsonl"
n1=$(wc -c < "$TMP/first.jsonl")
cmp -s "$TMP/first.jsonl" <(head -c "$n1" "$TMP/app.jsonl") && ok "the first run's lines kept byte for byte" || bad "the first run was overwritten"
[ "$(grep -c '"topic":"Start"' "$TMP/app.jsonl")" -eq 2 ] && ok "two Start lines" || bad "Start lines: $(grep -c '"topic":"Start"' "$TMP/app.jsonl")"
cmp -s "$TMP/first.jsonl" <(tail -c +"$((n1 + 1))" "$TMP/app.jsonl") && ok "the second run's lines equal the first's (deterministic)" || bad "second run differs"
t_first=$(grep -m 1 '"topic":"SupervisionLimits"' "$TMP/first.jsonl" | grep -o '"time_ns":[0-9]*' | cut -d: -f2)
[ "$t_first" = 1700000000100000000 ] && ok "time_ns of cycle 1 = the log's first frame (1700000000.000000 s, UNIX epoch) + one cycle" || bad "time_ns $t_first"
grep -m 1 '"topic":"Start"' "$TMP/first.jsonl" | grep -q '"log_start_ns":1700000000000000000}' && ok "Start line: log_start_ns of the log's first frame" || bad "Start: $(grep -m 1 Start "$TMP/first.jsonl")"
finish
