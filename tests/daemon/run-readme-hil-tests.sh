#!/usr/bin/env bash
# The README's HIL commands, exactly as written (the sh block between the
# "readme_hil" markers of README.md), run by bash in a scratch folder that
# looks like the repository's top folder (build/ -> this build, sim-feeds/
# -> the source's): the daemon with DDS inputs (sim-feeds/demo/demo-dds.conf)
# over the loopback configuration (sim-feeds/dds/cyclonedds-loopback.xml),
# `bcurve feed --replay` of the demo log at rate 5, `bcurve watch`. Checks
# that the supervision passes Indication, Warning, Intervention at the daemon
# and at the watcher, and the daemon's start line and summary.
# In a private network namespace when unshare allows it (the README's
# domain 0 is shared with anything else on this machine's loopback).
# Usage: run-readme-hil-tests.sh SOURCE_DIR BUILD_DIR
set -u
SRC="$(cd "$1" && pwd)"
BUILD="$(cd "$2" && pwd)"
if [ -z "${BC_IN_NETNS:-}" ] && unshare -n true 2> /dev/null; then
  exec unshare -n env BC_IN_NETNS=1 bash -c 'ip link set lo up && exec bash "$0" "$@"' "$0" "$@"
fi
. "$SRC/tests/cli/lib.sh"
scratch_dir
[ -n "${BC_IN_NETNS:-}" ] && echo "# in a private network namespace" || echo "# unshare not permitted: on the shared loopback"

awk '/<!-- readme_hil: begin -->/ { on = 1; next } /<!-- readme_hil: end -->/ { on = 0 } on && !/^```/' "$SRC/README.md" > "$TMP/hil.sh"
[ -s "$TMP/hil.sh" ] && ok "README: $(wc -l < "$TMP/hil.sh") lines of HIL commands" || { bad "no readme_hil block in README.md"; finish; exit 1; }
mkdir "$TMP/top"
ln -s "$BUILD" "$TMP/top/build"
ln -s "$SRC/sim-feeds" "$TMP/top/sim-feeds"
(cd "$TMP/top" && timeout 180 bash "$TMP/hil.sh") > "$TMP/out" 2> "$TMP/err"
rc=$?
[ "$rc" -eq 0 ] && ok "the commands ran (exit 0)" || bad "exit $rc: $(tail -n 5 "$TMP/err")"
grep -q '"frames": 22131,' "$TMP/out" && ok "feed: every frame of the demo log replayed" || bad "feed summary: $(cat "$TMP/out")"
start=$(grep '^brakecurved [0-9.]*: config sim-feeds/demo/demo-dds.conf' "$TMP/err")
case "$start" in
  *"inputs: DDS, DDS: domain 0,"*) ok "daemon start line: $start" ;;
  *) bad "start line: $(grep brakecurved "$TMP/err")" ;;
esac
summary=$(grep '^brakecurved: stopped (SIGINT/SIGTERM) after [0-9]* cycles, [0-9]* overruns' "$TMP/err")
[ -n "$summary" ] && ok "daemon summary: $summary" || bad "summary: $(grep brakecurved: "$TMP/err")"
rseq=$(grep '"topic":"SupervisionLimits"' "$TMP/top/hil.jsonl" | grep '"safe_reason":"none"' | sed 's/.*"status":"\([a-z]*\)".*/\1/' | uniq | tr '\n' ' ')
case "$rseq" in
  "normal indication overspeed warning intervention "*) ok "daemon record: $rseq" ;;
  *) bad "daemon record: $rseq" ;;
esac
wseq=$(grep '"topic":"SupervisionLimits"' "$TMP/top/hil-watch.jsonl" | grep '"safe_reason":"none"' | grep -o '"status":"[A-Za-z_]*"' | uniq | cut -d'"' -f4 | tr '\n' ' ' | tr 'A-Z' 'a-z')
case "$wseq" in
  *indication*warning*intervention*) ok "at the watcher: $wseq" ;;
  *) bad "at the watcher: $wseq" ;;
esac
finish
