#!/usr/bin/env bash
# Soak of brakecurved (docs/daemon.md, "Soak"): the daemon in real time on
# the bundled demo log looped (copies shifted by 150 s of log time, so the
# approach, the intervention and the standstill repeat), publishing over
# loopback DDS, for DURATION_S seconds. It samples the resident memory
# (VmRSS) and the open descriptors after a warm-up and again before the
# end, reads the cycle times from the record's Health lines and the
# overruns from the exit summary, prints the figures, and fails if the
# memory or the descriptors grew or a cycle overran.
#
# Usage: soak.sh BRAKECURVED SOURCE_DIR DURATION_S DOMAIN [--no-dds]
#   CI runs 120 s; the 1-hour figures of docs/daemon.md come from
#   nice -n 10 unshare -n sh -c 'ip link set lo up && tests/daemon/soak.sh \
#       build-rel/daemon/brakecurved . 3600 71'
# Memory may grow by at most RSS_SLACK_KB (default 512 kB: allocator and
# Cyclone DDS buffers that are touched late, one page at a time); the
# descriptors not at all.
set -u
D="$1"
SRC="$(cd "$2" && pwd)"
DUR="$3"
DOMAIN="$4"
NO_DDS="${5:-}"
DEMO="$SRC/sim-feeds/demo"
TMP="$(mktemp -d)"
pid=
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2> /dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT
. "$SRC/tests/cli/lib.sh"
dds_loopback bc-soak
SLACK="${RSS_SLACK_KB:-512}"

case "$DUR" in '' | *[!0-9]*) echo "soak: DURATION_S must be a whole number of seconds"; exit 2 ;; esac
[ "$DUR" -ge 60 ] || { echo "soak: DURATION_S must be at least 60"; exit 2; }
# warm-up: start-up, first DDS discovery, first pass through every status
WARM=$((DUR / 6 < 30 ? DUR / 6 : 30))
[ "$WARM" -ge 10 ] || WARM=10

# the demo log, looped: enough copies for the duration plus one
copies=$((DUR / 150 + 2))
awk -v n="$copies" '{ line[NR] = $0 } END {
  for (k = 0; k < n; k++)
    for (i = 1; i <= NR; i++) {
      split(line[i], f, " ")
      t = substr(f[1], 2, 17) + 150 * k
      printf "(%.6f) %s %s\n", t, f[2], f[3]
    }
}' "$DEMO/demo.candump" > "$TMP/looped.candump"
sed -e "s|\"demo-scenario.json\"|\"$DEMO/demo-scenario.json\"|" \
    -e "s|\"../trains/|\"$SRC/sim-feeds/trains/|" -e "s|\"../can/|\"$SRC/sim-feeds/can/|" \
    -e "s|\"demo.candump\"|\"$TMP/looped.candump\"|" \
    -e "s|\"domain\": 0|\"domain\": $DOMAIN|" "$DEMO/demo.conf" > "$TMP/soak.conf"
args=(--config "$TMP/soak.conf" --replay "$TMP/looped.candump" --record "$TMP/rec.jsonl" --state "$TMP/state")
[ "$NO_DDS" = --no-dds ] && args+=(--no-dds)

sample() { # sample PID: "rss_kB fds"
  local rss fds
  rss=$(awk '$1 == "VmRSS:" { print $2 }' "/proc/$1/status")
  fds=$(ls "/proc/$1/fd" | wc -l)
  echo "$rss $fds"
}

"$D" "${args[@]}" > "$TMP/out" 2> "$TMP/err" &
pid=$!
sleep "$WARM"
kill -0 "$pid" 2> /dev/null || { bad "daemon died during the warm-up: $(cat "$TMP/err")"; finish; exit 1; }
read -r rss0 fd0 < <(sample "$pid")
sleep $((DUR - WARM - 2))
kill -0 "$pid" 2> /dev/null || { bad "daemon died: $(cat "$TMP/err")"; finish; exit 1; }
read -r rss1 fd1 < <(sample "$pid")
sleep 2
kill -TERM "$pid"
wait "$pid"
rc=$?
pid=
[ "$rc" -eq 0 ] && ok "daemon ran $DUR s and stopped on SIGTERM (exit 0)" || bad "daemon exit $rc: $(cat "$TMP/err")"

summary=$(grep '^brakecurved: stopped' "$TMP/err")
cycles=$(echo "$summary" | sed -n 's/.* after \([0-9]*\) cycles.*/\1/p')
overruns=$(echo "$summary" | sed -n 's/.*cycles, \([0-9]*\) overruns.*/\1/p')
maxus=$(echo "$summary" | sed -n 's/.* max \([0-9]*\) us.*/\1/p')
# Health every second carries the window of the last 1024 cycles: the
# median of the windows' medians, the largest p99
grep '"topic":"Health"' "$TMP/rec.jsonl" | grep -o '"cycle_time_median_us":[0-9]*,"cycle_time_p99_us":[0-9]*' |
  awk -F'[:,]' '{ print $2, $4 }' > "$TMP/windows"
nh=$(wc -l < "$TMP/windows")
med=$(cut -d' ' -f1 "$TMP/windows" | sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }')
p99=$(cut -d' ' -f2 "$TMP/windows" | sort -n | tail -n 1)
echo "soak: duration ${DUR} s, warm-up ${WARM} s, cycles ${cycles:-?}, overruns ${overruns:-?}"
echo "soak: $summary"
echo "soak: cycle time median ${med} us, p99 ${p99} us (largest of ${nh} Health windows), max ${maxus:-?} us"
echo "soak: RSS ${rss0} kB at ${WARM} s, ${rss1} kB at $((DUR - 2)) s; descriptors ${fd0} -> ${fd1}"
missed=$(echo "$summary" | sed -n 's/.* overruns (\([0-9]*\) deadlines missed).*/\1/p')
# every 100 ms deadline of the run is either a cycle or a deadline missed
want=$((DUR * 10 - 20))
[ $((${cycles:-0} + ${missed:-0})) -ge "$want" ] && ok "$cycles cycles + ${missed:-?} deadlines missed (at least $want at 100 ms)" || bad "only ${cycles:-?} cycles and ${missed:-?} deadlines missed in $DUR s"
[ "${overruns:-x}" = 0 ] && ok "no overrun" || bad "overruns: ${overruns:-?} ($summary)"
[ "$((rss1 - rss0))" -le "$SLACK" ] && ok "memory flat: ${rss0} -> ${rss1} kB (at most +$SLACK kB)" || bad "memory grew: ${rss0} -> ${rss1} kB"
[ "$fd1" -eq "$fd0" ] && ok "descriptors flat: $fd0" || bad "descriptors: $fd0 -> $fd1"
# Health every 1 s of loop time, 1.1 s when a wake-up's jitter makes the
# tenth cycle end short of the second: at least 9 in 10 seconds
[ "${nh:-0}" -ge $((DUR * 9 / 10)) ] && ok "$nh Health lines with cycle times" || bad "Health lines with cycle times: ${nh:-0}"
finish
