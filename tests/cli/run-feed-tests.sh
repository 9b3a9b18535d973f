#!/usr/bin/env bash
# Command-line contract of `bcurve feed`: a `bcurve stop --trace` run of the
# KORAIL train turned into a candump log through the shipped DBC, read back
# by feed_check (candump reader + bcframes: CRC, counters, one frame of each
# message per period) and compared with the trace; the cruise prefix, the
# 2 s hold, distance integration, options, exit codes, one-line errors.
# Usage: run-feed-tests.sh BCURVE SOURCE_DIR FEED_CHECK
set -u
BC="$1"
SRC="$2"
CHECK="$3"
KOR="$SRC/sim-feeds/trains/korail-7600-20flat.json"
DBC="$SRC/sim-feeds/can/brakecurve.dbc"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
. "$(dirname "$0")/lib.sh"

one_line_error() { # one_line_error NAME [TEXT]: one stderr line "bcurve feed: ...TEXT..."
  local n
  n=$(wc -l < "$TMP/err")
  if [ "$n" -eq 1 ] && grep -q "^bcurve feed: .*${2:-}" "$TMP/err"; then ok "$1: one-line error"; else bad "$1: stderr has $n lines: $(cat "$TMP/err")"; fi
}

json_num() { # json_num KEY FILE: the number after "KEY":
  sed -n "s/^ *\"$1\": \([-0-9.eE+]*\),\{0,1\}$/\1/p" "$2" | head -n 1
}

near() { # near NAME ACTUAL EXPECTED TOL
  if awk -v a="$2" -v e="$3" -v t="$4" 'BEGIN { d = a - e; if (d < 0) d = -d; exit !(a != "" && d <= t) }'; then
    ok "$1 ($2, expected $3 +- $4)"
  else
    bad "$1: $2, expected $3 +- $4"
  fi
}

field() { # field N LINE: the N-th comma-separated field of a feed_check line
  echo "$2" | cut -d, -f"$1"
}

trace_col() { # trace_col COL T: column COL of the trace row at t_s = T (6 decimals)
  awk -F, -v c="$1" -v t="$2" '!/^#/ && $1 != "t_s" && sprintf("%.6f", $1) == sprintf("%.6f", t) { print $c; exit }' "$TMP/k.csv"
}

# --- help and registration
expect_exit 0 "bcurve --help" "$BC" --help
grep -q "^  feed " "$TMP/out" && ok "help lists feed" || bad "help lists feed"
expect_exit 0 "feed --help" "$BC" feed --help
for opt in --dbc --out --interface --start-epoch-s --period-ms --start-m --cruise-s --over-m --under-m --dds --train-id --domain --speed; do
  grep -q -- "$opt" "$TMP/out" || bad "feed --help documents $opt"
done
ok "feed --help documents every option"
grep -q "SpeedPosition" "$TMP/out" && ok "help documents the DDS samples" || bad "help documents the DDS samples"

# --- the KORAIL stop at 80 km/h, fed at 20 ms
expect_exit 0 "stop --trace KORAIL" "$BC" stop --train "$KOR" --v0-kmh 80 --brake emergency --trace "$TMP/k.csv"
STOP_T=$(json_num stop_time_s "$TMP/out")
STOP_D=$(json_num stop_distance_m "$TMP/out")
expect_exit 0 "feed the trace" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/k.log"
cp "$TMP/out" "$TMP/feed.json"
grep -q '"format": "brakecurve-feed/1"' "$TMP/feed.json" && ok "summary JSON" || bad "summary JSON: $(cat "$TMP/feed.json")"
grep -q "ignoring 2 columns not in measured run v1: p_bc_tail_bar, brake_force_n" "$TMP/err" \
  && ok "unknown trace columns named once" || bad "unknown columns note: $(cat "$TMP/err")"
PERIODS=$(json_num periods "$TMP/feed.json")
FRAMES=$(json_num frames "$TMP/feed.json")
# periods: tau = 0, 20 ms, ... up to stop time + 2 s
WANT_PERIODS=$(awk -v t="$STOP_T" 'BEGIN { printf "%d", int((t + 2) * 1e6 / 20000) + 1 }')
[ "$PERIODS" = "$WANT_PERIODS" ] && ok "periods cover the run and the 2 s hold ($PERIODS)" || bad "periods $PERIODS, expected $WANT_PERIODS"
[ "$FRAMES" = "$((3 * PERIODS))" ] && ok "three frames per period" || bad "frames $FRAMES for $PERIODS periods"
LINES=$(wc -l < "$TMP/k.log")
[ "$LINES" = "$FRAMES" ] && ok "one line per frame ($LINES)" || bad "$LINES lines, $FRAMES frames"
NBAD=$(grep -Evc '^\(17000000[0-2][0-9]\.[0-9]{6}\) can0 (100|110|120)#[0-9A-F]{16}$' "$TMP/k.log")
[ "$NBAD" = "0" ] && ok "every line is a candump -l classic frame of ids 100/110/120" || bad "$NBAD lines off the pattern: $(grep -Ev '^\(17000000[0-2][0-9]\.[0-9]{6}\) can0 (100|110|120)#[0-9A-F]{16}$' "$TMP/k.log" | head -n 2)"
head -n 1 "$TMP/k.log" | grep -q '^(1700000000.000000) can0 100#' && ok "first frame at the default epoch, odometry first" || bad "first line: $(head -n 1 "$TMP/k.log")"
sed -n 4p "$TMP/k.log" | grep -q '^(1700000000.020000) ' && ok "second period 20 ms later" || bad "line 4: $(sed -n 4p "$TMP/k.log")"

expect_exit 0 "feed_check decodes the log (CRC, counters, periods)" "$CHECK" "$DBC" "$TMP/k.log"
grep -q "^periods=$PERIODS odometry=$PERIODS position=$PERIODS brake=$PERIODS " "$TMP/out" \
  && ok "decoded counts" || bad "decoded: $(cat "$TMP/out")"
# Speeds and positions at period times that are trace rows (dt 0.01 s): the
# DBC resolutions are 0.001 m/s and 0.01 m, rounding half of that.
"$CHECK" "$DBC" "$TMP/k.log" --at 0 5 10 20 > "$TMP/at" 2> "$TMP/err"
n=0
for t in 0 5 10 20; do
  n=$((n + 1))
  line=$(sed -n "${n}p" "$TMP/at")
  near "speed at t=$t s decodes to the trace's v_mps" "$(field 2 "$line")" "$(trace_col 2 "$t")" 0.0006
  near "front at t=$t s decodes to the trace's s_m" "$(field 4 "$line")" "$(trace_col 3 "$t")" 0.006
  near "cylinder at t=$t s is 100 * p_bc_bar" "$(field 8 "$line")" "$(awk -v p="$(trace_col 5 "$t")" 'BEGIN { print 100 * p }')" 0.06
done
line=$(sed -n 2p "$TMP/at")
near "acceleration at t=5 s decodes to a_mps2" "$(field 3 "$line")" "$(trace_col 4 5)" 0.0006
near "default confidence at t=5 s: 1 m + 1 % of the distance" "$(field 5 "$line")" "$(awk -v s="$(trace_col 3 5)" 'BEGIN { print 1 + 0.01 * s }')" 0.051
[ "$(field 9 "$line")" = "1" ] && ok "emergency from the trace" || bad "emergency: $line"
line=$(sed -n 1p "$TMP/at")
near "brake pipe at t=0 is 100 * p_bp_bar" "$(field 7 "$line")" 500 0.06
# The hold: the last period, 2 s after the stop, shows a stopped train.
"$CHECK" "$DBC" "$TMP/k.log" --csv > "$TMP/all.csv"
last=$(tail -n 1 "$TMP/all.csv")
near "last period 2 s after the stop" "$(field 1 "$last")" "$(awk -v t="$STOP_T" 'BEGIN { print t + 2 }')" 0.02
near "stopped: speed 0 at the end" "$(field 2 "$last")" 0 0
near "stopped: acceleration 0 in the hold" "$(field 3 "$last")" 0 0
near "stopped: front at the stop distance" "$(field 4 "$last")" "$STOP_D" 0.006
NDEC=$(awk -F, 'NR > 2 && $4 + 0 < prev + 0 { n++ } { prev = $4 } END { print n + 0 }' "$TMP/all.csv")
[ "$NDEC" = "0" ] && ok "front position never decreases" || bad "front decreases $NDEC times"

# --- cruise prefix, start position, epoch, interface, period
expect_exit 0 "feed with --cruise-s 5 --start-m 1000" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/c.log" \
  --cruise-s 5 --start-m 1000 --start-epoch-s 1600000000.25 --interface vcan1 --period-ms 100 --over-m 2.5 --under-m 3
near "run_start_us is epoch + cruise" "$(json_num run_start_us "$TMP/out")" 1600000005250000 0
head -n 1 "$TMP/c.log" | grep -q '^(1600000000.250000) vcan1 100#' && ok "epoch and interface in the log" || bad "first line: $(head -n 1 "$TMP/c.log")"
"$CHECK" "$DBC" "$TMP/c.log" --at 0 2.5 5 15 > "$TMP/at" 2> "$TMP/err" && ok "cruise log decodes" || bad "cruise log: $(cat "$TMP/err")"
V0=$(trace_col 2 0)
line=$(sed -n 1p "$TMP/at")
near "cruise starts at start_m" "$(field 4 "$line")" 1000 0.006
near "cruise at the run's first speed" "$(field 2 "$line")" "$V0" 0.0006
near "cruise brake pipe 500 kPa" "$(field 7 "$line")" 500 0
[ "$(field 9 "$line")" = "0" ] && ok "no emergency while cruising" || bad "cruise emergency: $line"
near "constant --over-m" "$(field 5 "$line")" 2.5 0
near "constant --under-m" "$(field 6 "$line")" 3 0
line=$(sed -n 2p "$TMP/at")
near "cruise position moves at v0" "$(field 4 "$line")" "$(awk -v v="$V0" 'BEGIN { print 1000 + 2.5 * v }')" 0.006
near "cruise acceleration 0" "$(field 3 "$line")" 0 0
line=$(sed -n 3p "$TMP/at")
near "the run's first row at start_m + v0 * S" "$(field 4 "$line")" "$(awk -v v="$V0" 'BEGIN { print 1000 + 5 * v }')" 0.006
line=$(sed -n 4p "$TMP/at")
near "run t=10 s at start_m + v0 * S + s_m(10)" "$(field 4 "$line")" "$(awk -v v="$V0" -v s="$(trace_col 3 10)" 'BEGIN { print 1000 + 5 * v + s }')" 0.006
near "run t=10 s speed" "$(field 2 "$line")" "$(trace_col 2 10)" 0.0006

# --- a run without s_m, a_mps2, pressures: integration, slope, defaults
printf '# measured run v1\n# vehicle=hand\nv_mps,t_s\n10,0\n0,10\n' > "$TMP/h.csv"
expect_exit 0 "feed a run without s_m" "$BC" feed "$TMP/h.csv" --dbc "$DBC" --out "$TMP/h.log"
[ ! -s "$TMP/err" ] && ok "no note without unknown columns" || bad "stderr: $(cat "$TMP/err")"
"$CHECK" "$DBC" "$TMP/h.log" --at 5 10 > "$TMP/at"
line=$(sed -n 1p "$TMP/at")
# v = 10 - t: s(5) = 50 - 12.5 = 37.5 m, a = -1 m/s^2 (hand calculation)
near "speed interpolated between rows" "$(field 2 "$line")" 5 0.0006
near "distance is the integral of v" "$(field 4 "$line")" 37.5 0.006
near "acceleration is the slope of v" "$(field 3 "$line")" -1 0.0006
near "brake pipe defaults to 500 kPa" "$(field 7 "$line")" 500 0
near "cylinder defaults to 0" "$(field 8 "$line")" 0 0
line=$(sed -n 2p "$TMP/at")
near "distance at the end: 50 m" "$(field 4 "$line")" 50 0.006

# --- to stdout
expect_exit 0 "--out -" "$BC" feed "$TMP/h.csv" --dbc "$DBC" --out -
[ "$(wc -l < "$TMP/out")" = "$((3 * 601))" ] && ok "--out - writes only the log" || bad "stdout has $(wc -l < "$TMP/out") lines"

# --- wrong arguments: exit 2, one line
expect_exit 2 "feed without arguments" "$BC" feed
one_line_error "feed without arguments" "required"
expect_exit 2 "feed without --dbc" "$BC" feed "$TMP/k.csv" --out "$TMP/x.log"
one_line_error "feed without --dbc"
expect_exit 2 "feed without --out" "$BC" feed "$TMP/k.csv" --dbc "$DBC"
expect_exit 2 "unknown option" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --bogus 1
one_line_error "unknown option" "--bogus"
expect_exit 2 "two runs" "$BC" feed "$TMP/k.csv" "$TMP/h.csv" --dbc "$DBC" --out "$TMP/x.log"
expect_exit 2 "--period-ms 0" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --period-ms 0
one_line_error "--period-ms 0" "--period-ms"
expect_exit 2 "--period-ms not a number" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --period-ms fast
expect_exit 2 "--cruise-s negative" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --cruise-s -1
expect_exit 2 "--start-epoch-s negative" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --start-epoch-s -5
expect_exit 2 "--over-m missing value" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --over-m
expect_exit 2 "--interface with a space" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --interface "can 0"
expect_exit 2 "--interface too long" "$BC" feed "$TMP/k.csv" --dbc "$DBC" --out "$TMP/x.log" --interface abcdefghijklmnop
expect_exit 2 "neither --out nor --dds" "$BC" feed "$TMP/k.csv" --dbc "$DBC"
one_line_error "neither --out nor --dds" "required"
expect_exit 2 "--out without --dbc" "$BC" feed "$TMP/k.csv" --out "$TMP/x.log"
expect_exit 2 "--dds --domain 231" "$BC" feed "$TMP/k.csv" --dds --domain 231
one_line_error "--dds --domain 231" "--domain"
expect_exit 2 "--dds --domain 1.5" "$BC" feed "$TMP/k.csv" --dds --domain 1.5
expect_exit 2 "--dds --speed 0" "$BC" feed "$TMP/k.csv" --dds --speed 0
one_line_error "--dds --speed 0" "--speed"
expect_exit 2 "--dds --train-id too long" "$BC" feed "$TMP/k.csv" --dds --train-id abcdefghijklmnopqrstuvwxyz0123456
one_line_error "--dds --train-id too long" "--train-id"
expect_exit 2 "--dds with --out -" "$BC" feed "$TMP/k.csv" --dds --dbc "$DBC" --out -
[ ! -e "$TMP/x.log" ] && ok "usage errors write no log" || bad "usage error left $TMP/x.log"

# --- bad data: exit 1, one line naming file:line
expect_exit 1 "missing run file" "$BC" feed "$TMP/none.csv" --dbc "$DBC" --out "$TMP/x.log"
one_line_error "missing run file" "none.csv: cannot open"
printf '# measured run v1\nt_s,v_mps\n0,10\n1,fast\n' > "$TMP/bad.csv"
expect_exit 1 "non-numeric cell" "$BC" feed "$TMP/bad.csv" --dbc "$DBC" --out "$TMP/x.log"
one_line_error "non-numeric cell" "bad.csv:4: column 2 (v_mps): 'fast' is not a number"
printf '# measured run v1\nt_s,v_mps\n0,10\n1,9\n0.5,8\n' > "$TMP/time.csv"
expect_exit 1 "time decreasing" "$BC" feed "$TMP/time.csv" --dbc "$DBC" --out "$TMP/x.log"
one_line_error "time decreasing" "time.csv:5: t_s 0.5 is less than 1 on line 4"
printf '# measured run v1\nt_s,s_m\n0,0\n' > "$TMP/nov.csv"
expect_exit 1 "missing v_mps column" "$BC" feed "$TMP/nov.csv" --dbc "$DBC" --out "$TMP/x.log"
one_line_error "missing v_mps column" "nov.csv:2: header lacks the required column v_mps"
printf 't_s,v_mps\n0,10\n' > "$TMP/nover.csv"
expect_exit 1 "no version line" "$BC" feed "$TMP/nover.csv" --dbc "$DBC" --out "$TMP/x.log"
one_line_error "no version line" "nover.csv:1:"
printf '# measured run v1\nt_s,v_mps\n' > "$TMP/empty.csv"
expect_exit 1 "no rows" "$BC" feed "$TMP/empty.csv" --dbc "$DBC" --out "$TMP/x.log"
one_line_error "no rows" "no data rows after the header on line 2"
printf '# measured run v1\nt_s,v_mps\n0,\n1,\n' > "$TMP/nospeed.csv"
expect_exit 1 "no speed in any row" "$BC" feed "$TMP/nospeed.csv" --dbc "$DBC" --out "$TMP/x.log"
one_line_error "no speed in any row" "v_mps is empty"
[ ! -e "$TMP/x.log" ] && ok "data errors write no log" || bad "data error left $TMP/x.log"
expect_exit 1 "missing DBC" "$BC" feed "$TMP/k.csv" --dbc "$TMP/none.dbc" --out "$TMP/x.log"
one_line_error "missing DBC" "none.dbc"
sed 's/BC_Brake/BC_Brakes/' "$DBC" > "$TMP/other.dbc"
expect_exit 1 "DBC without BC_Brake" "$BC" feed "$TMP/k.csv" --dbc "$TMP/other.dbc" --out "$TMP/x.log"
one_line_error "DBC without BC_Brake" "other.dbc: DBC has no message BC_Brake"
expect_exit 1 "unwritable log" "$BC" feed "$TMP/h.csv" --dbc "$DBC" --out "$TMP/no/such/dir/x.log"
one_line_error "unwritable log" "cannot write"

finish
