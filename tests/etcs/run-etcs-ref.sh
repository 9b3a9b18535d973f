#!/usr/bin/env bash
# One ERA-tool reference case (tests/data/etcs/README-reference.md, "How to
# compare"): run `bcurve curves CASE.json --speeds 0:200:5` and compare every
# row of CASE.expected.csv with the output row of the same V_kmh:
# distances (*_m) within 0.25 m, decelerations (*_mps2) within 0.001 m/s^2,
# empty expected cells empty, non-empty ones non-empty. Prints the maximum
# deviation per column kind and exits 1 on any mismatch.
# Usage: run-etcs-ref.sh BCURVE CASE_JSON
set -u
BC="$1"
CASE="$2"
EXP="${CASE%.json}.expected.csv"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

if ! "$BC" curves "$CASE" --speeds 0:200:5 > "$TMP/got.csv" 2> "$TMP/err"; then
  echo "FAIL $(basename "$CASE"): bcurve failed: $(cat "$TMP/err")"
  exit 1
fi
[ -r "$EXP" ] || { echo "FAIL: no expected file $EXP"; exit 1; }

awk -F, -v tol_m=0.25 -v tol_a=0.001 -v name="$(basename "${CASE%.json}")" '
  function abs(x) { return x < 0 ? -x : x }
  BEGIN { maxm = -1; maxa = -1 }
  FNR == 1 {
    if (FILENAME == ARGV[1]) { for (k = 1; k <= NF; k++) gcol[$k] = k; ng = NF }
    else { for (k = 1; k <= NF; k++) ecol[k] = $k; ne = NF }
    next
  }
  FILENAME == ARGV[1] { got[$1 + 0] = $0; next }
  {
    rows++
    v = $1 + 0
    if (!(v in got)) { printf "FAIL %s: V=%s: row missing in the output\n", name, $1; bad++; next }
    split(got[v], g, ",")
    for (k = 2; k <= ne; k++) {
      c = ecol[k]
      if (!(c in gcol)) { printf "FAIL %s: column %s missing\n", name, c; bad++; continue }
      gv = g[gcol[c]]
      ev = $k
      if (ev == "" && gv == "") continue
      if (ev == "" || gv == "") {
        printf "FAIL %s: V=%s %s: expected \"%s\", got \"%s\"\n", name, $1, c, ev, gv; bad++; continue
      }
      d = abs(gv - ev)
      isacc = c ~ /_mps2$/
      tol = isacc ? tol_a : tol_m
      if (isacc) { if (d > maxa) { maxa = d; wa = c " at " $1 } }
      else { if (d > maxm) { maxm = d; wm = c " at " $1 } }
      if (d > tol) {
        printf "FAIL %s: V=%s %s: got %s, expected %s (|d| = %.4f > %g)\n", name, $1, c, gv, ev, d, tol
        bad++
      }
      cells++
    }
  }
  END {
    printf "%s: %d rows, %d cells compared; max |d| distance %.4f m (%s), deceleration %.6f m/s^2 (%s)\n",
      name, rows, cells, maxm < 0 ? 0 : maxm, wm == "" ? "-" : wm, maxa < 0 ? 0 : maxa, wa == "" ? "-" : wa
    if (bad > 0 || rows == 0) { printf "FAIL %s: %d mismatches\n", name, bad; exit 1 }
    print "ok " name
  }
' "$TMP/got.csv" "$EXP"
