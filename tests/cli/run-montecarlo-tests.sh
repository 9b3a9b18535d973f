#!/usr/bin/env bash
# Command-line contract of `bcurve montecarlo`: the --json keys, the same
# output for any --threads, the KORAIL mean and sd against the campaign
# (tests/data/reference/korail-freight.md: 754.9 m, 38.25 m; tolerances 5 % and
# 50 % as in the issue) with every source sampled, --sources, the curve
# check (--check-curve: keys, methods, exit 0 / 3), the SVG file, exit 2 on
# bad arguments.
# Usage: run-montecarlo-tests.sh BCURVE SOURCE_DIR
set -u
BC="$1"
SRC="$2"
KOR="$SRC/sim-feeds/trains/korail-7600-20flat.json"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
. "$(dirname "$0")/lib.sh"

MC=("$BC" montecarlo --train "$KOR" --v0-kmh 120 --brake emergency --runs 300 --seed 11)

json_num() { # json_num KEY FILE: the number after "KEY":
  sed -n "s/^ *\"$1\": \([-0-9.eE+]*\),\{0,1\}$/\1/p" "$2" | head -n 1
}

expect_exit 0 "json, one thread" "${MC[@]}" --json --threads 1
cp "$TMP/out" "$TMP/t1.json"
for key in runs seed mean_m sd_m quantiles_m; do
  if grep -q "^  \"$key\":" "$TMP/t1.json"; then ok "key $key"; else bad "key $key missing"; fi
done
if [ "$(json_num runs "$TMP/t1.json")" = 300 ] && [ "$(json_num seed "$TMP/t1.json")" = 11 ]; then
  ok "runs and seed echoed"
else bad "runs/seed: $(json_num runs "$TMP/t1.json") $(json_num seed "$TMP/t1.json")"; fi
if grep -q '"0.5":' "$TMP/t1.json"; then ok "median in quantiles_m"; else bad "no 0.5 quantile"; fi

expect_exit 0 "json, two threads" "${MC[@]}" --json --threads 2
if cmp -s "$TMP/out" "$TMP/t1.json"; then ok "same output for --threads 1 and 2"; else bad "output differs between --threads 1 and 2"; fi

mean=$(json_num mean_m "$TMP/t1.json")
sd=$(json_num sd_m "$TMP/t1.json")
if awk -v m="$mean" -v s="$sd" 'BEGIN { exit !(m >= 717.155 && m <= 792.645 && s >= 19.125 && s <= 57.375) }'; then
  ok "KORAIL mean $mean m, sd $sd m (754.9 +- 5 %, 38.25 +- 50 %)"
else bad "KORAIL mean $mean m, sd $sd m"; fi

expect_exit 0 "other seed" "$BC" montecarlo --train "$KOR" --v0-kmh 120 --brake emergency --runs 300 --seed 12 --json
if [ "$(json_num mean_m "$TMP/out")" != "$mean" ]; then ok "another seed, another mean"; else bad "seed 12 gives the same mean"; fi

expect_exit 0 "svg" "${MC[@]}" --svg "$TMP/h.svg"
if [ -s "$TMP/h.svg" ] && grep -q "<svg" "$TMP/h.svg" && grep -q "</svg>" "$TMP/h.svg" && grep -q "stopping distance \[m\]" "$TMP/h.svg" && grep -q "stops per [0-9.]* m bin" "$TMP/h.svg"; then
  ok "svg histogram written, axes with units"
else bad "svg missing or incomplete"; fi
# the mean and every quantile marked with its value in metres (the run's
# JSON, the same for any thread count, to 0.1 m); the axes' tick labels
# round: equal 1-2-5 steps (plot.c)
python3 - "$TMP/t1.json" "$TMP/h.svg" > "$TMP/svgcheck" 2>&1 << 'PY'
import json, math, re, sys
r = json.load(open(sys.argv[1]))
svg = open(sys.argv[2]).read()
labels = re.findall(r'<text[^>]*>([^<]*)</text>', svg)
assert "mean %.1f m" % r["mean_m"] in labels, "no mean label"
for p, q in r["quantiles_m"].items():
    want = "q%s %.1f m" % (p, q)
    assert want in labels, "no label " + want
for anchor in ("middle", "end"):
    ticks = [float(t) for t in re.findall(r'font-size="11" text-anchor="%s">([-0-9.]+)</text>' % anchor, svg)]
    steps = {round(b - a, 9) for a, b in zip(ticks, ticks[1:])}
    assert len(ticks) >= 4 and len(steps) == 1, "%s ticks %s" % (anchor, ticks)
    st = steps.pop()
    m = st / 10 ** math.floor(math.log10(st))
    assert min(abs(m - k) for k in (1, 2, 5)) < 1e-6, "step %g not 1-2-5" % st
print("ok")
PY
[ "$(cat "$TMP/svgcheck")" = ok ] && ok "svg: mean and quantiles labelled in m, round 1-2-5 ticks" || bad "svg labels: $(cat "$TMP/svgcheck")"
if grep -q "^mean " "$TMP/out"; then ok "text summary"; else bad "no text summary: $(cat "$TMP/out")"; fi

# --sources: friction alone, then nothing (every stop the nominal one)
FR=("$BC" montecarlo --train "$KOR" --v0-kmh 120 --brake emergency --runs 1000 --seed 5 --sources friction)
expect_exit 0 "friction only" "${FR[@]}" --json
if grep -A 2 '"delay": {' "$TMP/out" | grep -q '"sampled": false' && grep -A 2 '"friction": {' "$TMP/out" | grep -q '"sampled": true'; then
  ok "sources echoed"
else bad "sources: $(grep -A 3 '"sources"' "$TMP/out")"; fi
expect_exit 0 "no source" "${MC[@]}" --sources none --runs 20 --json
if awk -v s="$(json_num sd_m "$TMP/out")" 'BEGIN { exit !(s < 1e-6) }'; then ok "no source: sd 0"; else bad "no source: sd $(json_num sd_m "$TMP/out")"; fi

# curve check: importance sampling chosen automatically at 0.99 with 1000
# runs ((1 - c) N = 10 < 50); the keys; the same output for 1 and 2 threads
expect_exit 0 "check, auto, 0.99" "${FR[@]}" --check-curve --confidence 0.99 --pilot-runs 300 --json --threads 1 --check-speeds-kmh 60,120
cp "$TMP/out" "$TMP/c1.json"
for key in confidence curve_m exceed_p exceed_se exceed_upper method ess holds v_max_kmh worst_v0_kmh holds_at_every_speed derivation speeds; do
  if grep -q "^    \"$key\":" "$TMP/c1.json"; then ok "check key $key"; else bad "check key $key missing"; fi
done
if grep -q '"method": "importance"' "$TMP/c1.json" && grep -q '"holds": true' "$TMP/c1.json"; then
  ok "importance sampling chosen, curve holds (exit 0)"
else bad "check: $(grep -A 20 '"check"' "$TMP/c1.json")"; fi
python3 -c "
import json, sys
c = json.load(open(sys.argv[1]))['check']
assert c['v_max_kmh'] == 120 and [s['v0_kmh'] for s in c['speeds']] == [60, 120]
assert c['worst_v0_kmh'] in (60, 120) and c['derivation']['method'] == 'importance'
assert all(s['exceed_upper'] <= 0.01 for s in c['speeds'])
" "$TMP/c1.json" && ok "check: model for max_speed_kmh 120 checked at 60 and 120 km/h, worst named" || bad "check speeds: $(grep -A 30 '"speeds"' "$TMP/c1.json")"
expect_exit 0 "check, two threads" "${FR[@]}" --check-curve --confidence 0.99 --pilot-runs 300 --json --threads 2 --check-speeds-kmh 60,120
if cmp -s "$TMP/out" "$TMP/c1.json"; then ok "check: same output for --threads 1 and 2"; else bad "check output differs between --threads 1 and 2"; fi
# plain sampling cannot show 0.999 with 300 stops (Clopper-Pearson bound
# >= 3 / 300): exit 3, text says so
expect_exit 3 "check, plain, not shown" "${MC[@]}" --sources friction --check-curve --confidence 0.999 --method plain --check-speeds-kmh 120 --svg "$TMP/c.svg"
if grep -q "^curve not shown to hold" "$TMP/out" && grep -q "plain, 300 stops" "$TMP/out"; then ok "text check"; else bad "text check: $(cat "$TMP/out")"; fi
grep -q ">checked curve [0-9.]* m (99.9 %)</text>" "$TMP/c.svg" && ok "svg: the checked curve distance marked" || bad "svg without the checked curve: $(grep -o 'checked[^<]*' "$TMP/c.svg")"
! grep -q "checked curve" "$TMP/h.svg" && ok "svg without --check-curve: no curve marked" || bad "curve marked without --check-curve"

expect_exit 0 "help" "$BC" montecarlo --help
if grep -q -- "--correlation" "$TMP/out" && grep -q -- "--threads" "$TMP/out" && grep -q -- "--check-curve" "$TMP/out" && grep -q -- "--sources" "$TMP/out"; then ok "help documents options"; else bad "help incomplete"; fi

expect_exit 2 "no arguments" "$BC" montecarlo
expect_exit 2 "missing seed" "$BC" montecarlo --train "$KOR" --v0-kmh 120 --brake emergency --runs 10
expect_exit 2 "runs 1" "${MC[@]}" --runs 1
expect_exit 2 "runs not whole" "${MC[@]}" --runs 10.5
expect_exit 2 "bad seed" "${MC[@]}" --seed -3
expect_exit 2 "bad brake" "${MC[@]}" --brake hard
expect_exit 2 "threads 0" "${MC[@]}" --threads 0
expect_exit 2 "correlation 2" "${MC[@]}" --correlation 2
expect_exit 2 "v0 0" "${MC[@]}" --v0-kmh 0
expect_exit 2 "confidence 1.5" "${MC[@]}" --check-curve --confidence 1.5
if grep -q -- "--confidence: '1.5' is not one of the M_NVEBCL levels" "$TMP/err"; then ok "confidence message"; else bad "confidence message: $(cat "$TMP/err")"; fi
expect_exit 2 "confidence 0.95 (not a level)" "${MC[@]}" --check-curve --confidence 0.95
expect_exit 2 "confidence not a number" "${MC[@]}" --check-curve --confidence high
expect_exit 2 "confidence without check" "${MC[@]}" --confidence 0.99
expect_exit 2 "check with service" "${MC[@]}" --check-curve --brake service
expect_exit 2 "bad method" "${MC[@]}" --check-curve --method fast
expect_exit 2 "pilot runs 5" "${MC[@]}" --check-curve --pilot-runs 5
expect_exit 2 "check speed 0" "${MC[@]}" --check-curve --check-speeds-kmh 0
expect_exit 2 "check speeds not numbers" "${MC[@]}" --check-curve --check-speeds-kmh 60,fast
expect_exit 1 "check speed above the model's v_max" "${MC[@]}" --check-curve --check-speeds-kmh 130 --runs 20
grep -q "above the model's v_max 120 km/h" "$TMP/err" && ok "speed above v_max named" || bad "speed above v_max: $(cat "$TMP/err")"
grep -v '"max_speed_kmh"' "$KOR" > "$TMP/nomax.json"
expect_exit 1 "check without a max speed" "$BC" montecarlo --train "$TMP/nomax.json" --v0-kmh 120 --brake emergency --runs 20 --seed 1 --check-curve
grep -q "nomax.json has no max_speed_kmh; give the speed the model must cover with --curve-v-max-kmh" "$TMP/err" \
  && ok "no max speed: refused, --curve-v-max-kmh named" || bad "no max speed: $(cat "$TMP/err")"
expect_exit 1 "check without friction statistics" "$BC" montecarlo --train "$SRC/sim-feeds/trains/ade19.json" --v0-kmh 50 \
  --brake emergency --runs 20 --seed 1 --check-curve --confidence 0.99 --set vehicles[0].brake.friction.cv=0
grep -q "ade19.json: no friction statistics" "$TMP/err" && ok "no friction statistics: refused" || bad "no statistics: $(cat "$TMP/err")"
expect_exit 2 "unknown source" "${MC[@]}" --sources friction,snow
if grep -q -- "--sources: 'snow'" "$TMP/err"; then ok "source message"; else bad "source message: $(cat "$TMP/err")"; fi
expect_exit 2 "delay cv 2" "${MC[@]}" --delay-cv 2
expect_exit 2 "adhesion correlation -1" "${MC[@]}" --adhesion-correlation -1
expect_exit 2 "pipe correlation (no such option)" "${MC[@]}" --pipe-correlation 0.5
expect_exit 2 "unknown option" "${MC[@]}" --frobnicate
if [ "$(wc -l < "$TMP/err")" -eq 1 ] && grep -q "^bcurve montecarlo: " "$TMP/err"; then ok "one-line error"; else bad "error: $(cat "$TMP/err")"; fi
expect_exit 1 "missing train file" "$BC" montecarlo --train "$TMP/none.json" --v0-kmh 120 --brake emergency --runs 10 --seed 1
expect_exit 1 "svg unwritable" "${MC[@]}" --svg "$TMP/no/such/dir/h.svg"

# brake failures in the derived model: the train file's brake_failure_p;
# ADE 19's one brake unit leaves no finite curve at 99.9999999 %, named
ADE="$SRC/sim-feeds/trains/ade19.json"
expect_exit 1 "one brake unit, failures 1e-4, 99.9999999 %" "$BC" montecarlo --train "$ADE" --v0-kmh 80 \
  --brake emergency --runs 20 --seed 1 --check-curve --confidence 0.999999999 --check-speeds-kmh 80 \
  --set brake_failure_p=1e-4
grep -q "ade19.json: with 1 of the train's 1 brake units failed (each with probability 0.0001 per demand: 0.0001 for this stratum)" "$TMP/err" \
  && grep -q "(no brake force is left): no finite curve can hold it" "$TMP/err" \
  && ok "no finite curve: the failed stratum named" || bad "one unit: $(cat "$TMP/err")"
if [ "$(wc -l < "$TMP/err")" -eq 1 ]; then ok "one-line error"; else bad "error: $(cat "$TMP/err")"; fi
expect_exit 0 "four brake units, failures 1e-4, 99.9 %" "$BC" montecarlo --train "$ADE" --v0-kmh 80 \
  --brake emergency --runs 400 --seed 1 --check-curve --confidence 0.999 --check-speeds-kmh 80 \
  --set brake_failure_p=1e-4 --set 'vehicles[0].brake_units=4' --json --pilot-runs 300
grep -q '"brake_failure_p": 0.0001' "$TMP/out" && grep -q '"failure_strata": 2' "$TMP/out" \
  && ok "derivation's failures in the JSON" || bad "derivation JSON: $(grep -A12 derivation "$TMP/out")"
expect_exit 2 "--derive-as-checked without --check-curve" "${MC[@]}" --derive-as-checked
expect_exit 0 "derived as checked (failures given on the command line)" "$BC" montecarlo --train "$ADE" --v0-kmh 80 \
  --brake emergency --runs 400 --seed 1 --check-curve --confidence 0.999 --check-speeds-kmh 80 \
  --brake-failure-p 1e-4 --set 'vehicles[0].brake_units=4' --derive-as-checked --pilot-runs 300
grep -q "the sources as checked" "$TMP/out" && grep -q "brake failures p 0.0001 per unit in the derivation: 2 strata sampled" "$TMP/out" \
  && ok "derived as checked: named" || bad "as checked: $(cat "$TMP/out")"
expect_exit 1 "brake_failure_p out of range" "$BC" montecarlo --train "$ADE" --v0-kmh 80 --brake emergency --runs 20 --seed 1 \
  --set brake_failure_p=0.7
grep -q "brake_failure_p" "$TMP/err" && ok "brake_failure_p range named" || bad "range: $(cat "$TMP/err")"

expect_exit 1 "failures too probable to stratify" "$BC" montecarlo --train "$SRC/sim-feeds/trains/korail-7600-50flat.json" \
  --v0-kmh 120 --brake emergency --runs 100 --seed 1 --check-curve --confidence 0.99 --check-speeds-kmh 120 \
  --set 'vehicles[*].brake_units=16' --set brake_failure_p=0.5
grep -q "korail-7600-50flat.json: the brake failure probability is too large for the level: more than 512 strata" "$TMP/err" \
  && ok "too many strata: named" || bad "too many strata: $(cat "$TMP/err")"

finish
