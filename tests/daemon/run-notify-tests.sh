#!/usr/bin/env bash
# sd_notify from brakecurved (docs/daemon.md): with its own NOTIFY_SOCKET the
# daemon sends EXTEND_TIMEOUT_USEC before its train file's derivation,
# READY=1, then WATCHDOG=1 at half of WATCHDOG_USEC while its
# loop advances, and none while the loop is stalled (SIGSTOP for 1 s).
# Usage: run-notify-tests.sh BRAKECURVED SOURCE_DIR
set -u
D="$1"
SRC="$2"
DEMO="$SRC/sim-feeds/demo"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
. "$SRC/tests/cli/lib.sh"
command -v python3 > /dev/null || { echo "SKIP: python3 is needed to listen on the notify socket"; exit 77; }

awk '{ t = substr($1, 2, 17) + 0; if (t < 1700000006.0) print }' "$DEMO/demo.candump" > "$TMP/short.candump"
# the listener: one line "elapsed_s message" per datagram, until no message for
# 3 s after READY=1 (the daemon's start-up, its derivation of the train file's
# model, may take long in sanitizer builds: 60 s before)
python3 - "$TMP/notify" > "$TMP/messages" << 'PY' &
import socket, sys, time
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(sys.argv[1])
s.settimeout(60.0)
t0 = time.monotonic()
while True:
    try:
        m = s.recv(4096).decode()
    except socket.timeout:
        break
    if "READY=1" in m.splitlines():
        s.settimeout(3.0)
    for line in m.splitlines():
        print("%.3f %s" % (time.monotonic() - t0, line), flush=True)
PY
listener=$!
for _ in $(seq 50); do [ -S "$TMP/notify" ] && break; sleep 0.1; done
NOTIFY_SOCKET="$TMP/notify" WATCHDOG_USEC=400000 "$D" --config "$DEMO/demo.conf" \
  --replay "$TMP/short.candump" --no-dds > "$TMP/out" 2> "$TMP/err" &
daemon=$!
# stall the loop 2 s after READY (start-up may take long in sanitizer builds)
for _ in $(seq 600); do grep -q READY=1 "$TMP/messages" 2> /dev/null && break; sleep 0.1; done
sleep 2
kill -STOP "$daemon"
sleep 1
kill -CONT "$daemon"
wait "$daemon"
rc=$?
wait "$listener"
[ "$rc" -eq 0 ] && ok "daemon ran (exit 0)" || bad "daemon exit $rc: $(cat "$TMP/err")"
# the train file's derivation first extends the start timeout, then READY=1
first=$(grep -v '^[0-9.]* STATUS=' "$TMP/messages" | head -n 2 | cut -d' ' -f2 | tr '\n' ' ')
[ "$first" = "EXTEND_TIMEOUT_USEC=300000000 READY=1 " ] && ok "EXTEND_TIMEOUT_USEC (the derivation), then READY=1" \
  || bad "first messages: $first"
grep -q ' STATUS=deriving the braking model of .*korail-7600-20flat.json' "$TMP/messages" \
  && ok "STATUS names the derivation" || bad "no derivation STATUS: $(head -3 "$TMP/messages")"
grep -q ' STATUS=supervising train demo' "$TMP/messages" && ok "STATUS sent" || bad "no STATUS"
grep -q ' STOPPING=1' "$TMP/messages" && ok "STOPPING=1 at the end" || bad "no STOPPING"
n=$(grep -c ' WATCHDOG=1' "$TMP/messages")
# 6 s of log, 1 s of it stalled: about 5 s of pings every 0.2 s
if [ "$n" -ge 18 ] && [ "$n" -le 32 ]; then ok "$n WATCHDOG=1 at half of 0.4 s"; else bad "$n WATCHDOG=1"; fi
gaps=$(grep ' WATCHDOG=1' "$TMP/messages" | awk 'NR > 1 { g = $1 - prev; if (g > 0.8) big++; else if (g > max) max = g } { prev = $1 } END { printf "%d %.3f", big, max }')
big=${gaps% *}
max=${gaps#* }
[ "$big" -eq 1 ] && ok "one gap while the loop was stalled" || bad "$big long gaps"
awk -v m="$max" 'BEGIN { exit !(m < 0.35) }' && ok "otherwise at most $max s between pings" || bad "longest regular gap $max s"
finish
