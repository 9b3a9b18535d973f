#!/usr/bin/env bash
# Command-line contract of `bcurve curves` (docs/scenario.md 8):
# options, exit codes, one-line errors with nothing on stdout, the grid, the
# number formats, the JSON and SVG forms.
# Usage: run-curves-cli-tests.sh BCURVE REFERENCE_DIR
set -u
BC="$1"
REF="$2"
CASE="$REF/lambda-pasinp-100.json"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
. "$(dirname "$0")/lib.sh"

# error_contract NAME [PREFIX]: one stderr line starting with PREFIX, empty stdout
error_contract() {
  local n prefix="${2:-bcurve}"
  n=$(wc -l < "$TMP/err")
  if [ "$n" -eq 1 ] && grep -q "^$prefix" "$TMP/err"; then ok "$1: one-line error"; else bad "$1: stderr has $n lines: $(cat "$TMP/err")"; fi
  if [ ! -s "$TMP/out" ]; then ok "$1: nothing on stdout"; else bad "$1: stdout not empty"; fi
}

# a scenario derived from the reference case by a python-free substitution
derive() { # derive NAME SED_EXPR
  sed -e "$2" "$CASE" > "$TMP/$1.json"
}

# --- help and registration
expect_exit 0 "bcurve --help" "$BC" --help
grep -q "curves" "$TMP/out" && ok "help lists curves" || bad "help lists curves"
expect_exit 0 "curves --help" "$BC" curves --help
for opt in --speeds --format --help csv json svg; do
  grep -q -- "$opt" "$TMP/out" || bad "curves --help documents $opt"
done
ok "curves --help documents every option"

# --- usage errors: exit 2
expect_exit 2 "no scenario" "$BC" curves
error_contract "no scenario" "bcurve curves:"
expect_exit 2 "two scenarios" "$BC" curves "$CASE" "$CASE"
error_contract "two scenarios" "bcurve curves:"
expect_exit 2 "unknown option" "$BC" curves "$CASE" --bogus
error_contract "unknown option" "bcurve curves:"
for spec in "0:200" "a:200:5" "0:200:0" "0:200:-5" "10:5:1" "-5:10:1" "0:200:5:1" "0:100:0.0001"; do
  expect_exit 2 "--speeds $spec" "$BC" curves "$CASE" --speeds "$spec"
  error_contract "--speeds $spec" "bcurve curves:"
done
expect_exit 2 "--speeds twice" "$BC" curves "$CASE" --speeds 0:10:5 --speeds 0:10:5
expect_exit 2 "--speeds without value" "$BC" curves "$CASE" --speeds
error_contract "--speeds without value" "bcurve curves:"
expect_exit 2 "bad --format" "$BC" curves "$CASE" --format xml
error_contract "bad --format" "bcurve curves:"

# --- data errors: exit 1, "bcurve: FILE: PATH: reason"
expect_exit 1 "missing scenario file" "$BC" curves "$TMP/none.json"
error_contract "missing scenario file" "bcurve: "
grep -q "none.json" "$TMP/err" && ok "missing file named" || bad "missing file named"
derive badkey 's/"sb_command": false/"sb_comand": false/'
expect_exit 1 "unknown key" "$BC" curves "$TMP/badkey.json"
error_contract "unknown key" "bcurve: "
grep -q "badkey.json: train" "$TMP/err" && ok "unknown key: FILE: PATH" || bad "unknown key message: $(cat "$TMP/err")"
derive downhill 's/"gradients": \[{"from_m": 0.0, "permille": 0.0}\]/"gradients": [{"from_m": 0.0, "permille": 0.0}, {"from_m": 6500.0, "permille": -150.0}]/'
expect_exit 1 "deceleration <= 0" "$BC" curves "$TMP/downhill.json"
error_contract "deceleration <= 0" "bcurve: "
grep -q "downhill.json: track.gradients: " "$TMP/err" && ok "deceleration error names FILE: PATH" || bad "deceleration message: $(cat "$TMP/err")"

# --- csv
expect_exit 0 "default grid" "$BC" curves "$CASE"
[ "$(head -n 1 "$TMP/out")" = "V_kmh,A_safe_mps2,A_expected_mps2,EBD_m,SBD_m,EBI_m,SBI1_m,SBI2_m,FLOI_m,W_m,P_m,I_m" ] \
  && ok "csv header" || bad "csv header: $(head -n 1 "$TMP/out")"
[ "$(wc -l < "$TMP/out")" -eq 38 ] && ok "default grid 0:180:5 (37 rows)" || bad "default grid rows: $(wc -l < "$TMP/out")"
[ "$(tail -n 1 "$TMP/out" | cut -d, -f1)" = "180" ] && ok "default grid ends at max_speed_kmh" || bad "last row $(tail -n 1 "$TMP/out")"
grep -q '^0,0.826000,0.826000,0.000,0.000,,,,,,,$' "$TMP/out" && ok "row 0 format" || bad "row 0: $(sed -n 2p "$TMP/out")"
expect_exit 0 "grid 0:1:0.3" "$BC" curves "$CASE" --speeds 0:1:0.3
[ "$(cut -d, -f1 "$TMP/out" | tr '\n' ' ')" = "V_kmh 0 0.3 0.6 0.9 " ] && ok "grid by multiplication, trailing zeros removed" \
  || bad "grid: $(cut -d, -f1 "$TMP/out" | tr '\n' ' ')"
expect_exit 0 "grid 0.1:0.3:0.1 (1e-9 tolerance)" "$BC" curves "$CASE" --speeds 0.1:0.3:0.1
[ "$(wc -l < "$TMP/out")" -eq 4 ] && ok "0.1:0.3:0.1 has 3 rows" || bad "0.1:0.3:0.1 rows: $(wc -l < "$TMP/out")"
expect_exit 0 "--speeds=" "$BC" curves "$CASE" --speeds=100:100:1 --format=csv
row=$(sed -n 2p "$TMP/out")
case "$row" in 100,0.826000,0.826000,467.07*,467.07*,762.35*,467.07*,762.35*,762.35*,817.9*,873.46*,1282.35*) ok "100 km/h row (docs/etcs.md 7.7)" ;; *) bad "100 km/h row: $row" ;; esac
awk -F, 'NR > 1 { for (k = 4; k <= NF; k++) if ($k != "" && $k !~ /^-?[0-9]+\.[0-9][0-9][0-9]$/) exit 1 }' "$TMP/out" \
  && ok "distances %.3f" || bad "distance format"
derive v4 's/"baseline": "3.3.0"/"baseline": "4.0.0"/'
expect_exit 0 "4.0.0" "$BC" curves "$TMP/v4.json" --speeds 100:100:1
i=$(sed -n 2p "$TMP/out" | cut -d, -f12)
awk -v i="$i" 'BEGIN { exit !(i > 1393.45 && i < 1393.47) }' && ok "4.0.0 I(100) = 1393.46" || bad "4.0.0 I(100) = $i"

# --- an LOA target: the EBD passes R at V_target + dV_ebi
derive loa 's/"target": {"kind": "eoa_svl", "eoa_m": 7000.0, "svl_m": 7000.0},/"target": {"kind": "loa", "location_m": 7000.0, "speed_kmh": 40.0}/; /"release_speed"/d'
expect_exit 0 "loa target" "$BC" curves "$TMP/loa.json" --speeds 37.5:50:2.5
[ "$(grep '^47.5,' "$TMP/out" | cut -d, -f4)" = "0.000" ] && ok "LOA EBD(47.5) = 0" || bad "LOA EBD(47.5): $(grep '^47.5,' "$TMP/out")"
[ "$(grep '^37.5,' "$TMP/out")" = "37.5,,,,,,,,,,," ] && ok "LOA below V_target: all empty" || bad "LOA 37.5: $(grep '^37.5,' "$TMP/out")"

# --- json
expect_exit 0 "json" "$BC" curves "$CASE" --speeds 0:200:5 --format json
for key in '"format":"brakecurve-curves/1"' '"name":"Lambda PasInP 100%"' '"baseline":"3.3.0"' \
           '"target":{"kind":"eoa_svl"' '"v_release_kmh":30' '"rsm_start_m":130.6' '"columns":["V_kmh","A_safe_mps2"' '"rows":['; do
  grep -qF "$key" "$TMP/out" || bad "json has $key"
done
ok "json keys"
[ "$(grep -c '^\[' "$TMP/out")" -eq 41 ] && ok "json 41 rows" || bad "json rows: $(grep -c '^\[' "$TMP/out")"
grep -q '^\[0,0.826,0.826,0,0,null,null,null,null,null,null,null\],$' "$TMP/out" && ok "json null cells" || bad "json row 0: $(grep '^\[0,' "$TMP/out")"
if command -v python3 > /dev/null; then
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert len(d["rows"]) == 41 and len(d["rows"][0]) == 12' "$TMP/out" \
    && ok "json parses" || bad "json does not parse"
fi

# --- svg
expect_exit 0 "svg" "$BC" curves "$CASE" --speeds 0:200:5 --format svg
grep -q "<svg" "$TMP/out" && grep -q "</svg>" "$TMP/out" && ok "svg document" || bad "svg document"
for label in "Lambda PasInP 100%" ">EBD<" ">SBD<" ">EBI<" ">SBI1<" ">SBI2<" ">W<" ">P<" ">I<" ">MRSP<" ">release speed<" ">RSM start<" "[m]" "[km/h]"; do
  grep -qF -- "$label" "$TMP/out" || bad "svg has $label"
done
ok "svg legend, title and axes"
# the target's EoA / SvL (7000 m, the case's) and the indication point at the
# train state's 160 km/h: the I column of the CSV at 160 km/h, 2682.014 m, to 1 m
grep -qF ">EoA 7000 m<" "$TMP/out" && grep -qF ">SvL 7000 m<" "$TMP/out" && ok "svg: EoA and SvL marked" || bad "svg: no EoA/SvL marks"
grep -qF ">indication point 2682 m before R<" "$TMP/out" && ok "svg: indication point at the train's speed" \
  || bad "svg indication point: $(grep -o 'indication point[^<]*' "$TMP/out")"
ticks=$(grep -o 'font-size="11" text-anchor="middle">[-0-9.]*<' "$TMP/out" | grep -o '>[-0-9.]*' | tr -d '>' | tr '\n' ' ')
[ "$(echo "$ticks" | awk '{ s = $2 - $1; for (i = 2; i < NF; i++) if ($(i + 1) - $i != s) { print "uneven"; exit } m = s / 10 ^ int(log(s) / log(10)); print (m == 1 || m == 2 || m == 5) ? "round" : "not" }')" = round ] \
  && ok "svg: distance ticks in equal 1-2-5 steps ($ticks)" || bad "svg distance ticks: $ticks"

# --- --train: a gamma model derived from a train file (docs/gamma-physics.md "Using it")
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
KORAIL="$ROOT/sim-feeds/trains/korail-7600-20flat.json"
ADE19="$ROOT/sim-feeds/trains/ade19.json"
GCASE="$REF/gamma-frinp.json" # freight_P, max 180 km/h, M_NVEBCL 99.999999, EOA 7000 m, -2..+2 permille
expect_exit 0 "curves --help (train)" "$BC" curves --help
for opt in --train --train-set --confidence-level "seed 1" "100000 Monte Carlo draws" "without friction statistics is refused" kdry_extrapolated kdry_method "every uncertainty source"; do
  grep -q -- "$opt" "$TMP/out" || bad "curves --help documents $opt"
done
ok "curves --help documents --train, its options, the seed and the warnings"

expect_exit 1 "missing train file" "$BC" curves "$GCASE" --train "$TMP/none-train.json"
error_contract "missing train file" "bcurve: "
grep -q "none-train.json" "$TMP/err" && ok "missing train file named" || bad "missing train file: $(cat "$TMP/err")"
for lvl in 97 99.95 100 abc; do
  expect_exit 2 "--confidence-level $lvl" "$BC" curves "$GCASE" --train "$KORAIL" --confidence-level "$lvl"
  error_contract "--confidence-level $lvl" "bcurve curves:"
done
expect_exit 2 "--confidence-level without --train" "$BC" curves "$GCASE" --confidence-level 50
error_contract "--confidence-level without --train" "bcurve curves:"
expect_exit 2 "--train-set without --train" "$BC" curves "$GCASE" --train-set adhesion.mu0=0.3
error_contract "--train-set without --train" "bcurve curves:"
expect_exit 2 "--train-set not KEY=VALUE" "$BC" curves "$GCASE" --train "$KORAIL" --train-set adhesion.mu0
error_contract "--train-set not KEY=VALUE" "bcurve curves:"
expect_exit 2 "--train twice" "$BC" curves "$GCASE" --train "$KORAIL" --train "$KORAIL"
error_contract "--train twice" "bcurve curves:"
expect_exit 1 "--train-set unknown key" "$BC" curves "$GCASE" --train "$KORAIL" --train-set bogus=1
error_contract "--train-set unknown key" "bcurve: "
# adhesion mu0 0.1: the locomotive's force at mean friction exceeds its
# adhesion limit (as tests/test_gamma_physics.c adhesion_limited_train_is_refused)
expect_exit 1 "adhesion-limited train refused" "$BC" curves "$GCASE" --train "$KORAIL" --train-set adhesion.mu0=0.1
error_contract "adhesion-limited train refused" "bcurve: "
grep -q "korail-7600-20flat.json: no gamma braking model.*adhesion" "$TMP/err" && ok "adhesion refusal names FILE and reason" \
  || bad "adhesion refusal: $(cat "$TMP/err")"
sed -e 's/"M_NVEBCL": 99.999999/"M_NVEBCL": 97.0/' "$GCASE" > "$TMP/ebcl97.json"
expect_exit 1 "M_NVEBCL not a level" "$BC" curves "$TMP/ebcl97.json" --train "$KORAIL"
error_contract "M_NVEBCL not a level" "bcurve: "
grep -q "ebcl97.json: national_values.M_NVEBCL: 97" "$TMP/err" && ok "M_NVEBCL error names FILE: PATH" || bad "M_NVEBCL: $(cat "$TMP/err")"
expect_exit 0 "M_NVEBCL not a level, --confidence-level given" "$BC" curves "$TMP/ebcl97.json" --train "$KORAIL" \
  --confidence-level 99.9 --speeds 120:120:1

# KORAIL at 50 % and 99.9999999 %, EBD at 120 km/h. Plausibility against the
# KORAIL stops from 120 km/h (measured mean 754.9 m, simulated 758.4 m, both
# with build-up and running resistance): the EBD has neither and is a safe
# distance, so it must lie in 700 .. 2500 m and grow with the level.
ebd120() { grep '^120,' "$TMP/out" | cut -d, -f4; }
expect_exit 0 "KORAIL 50 %" "$BC" curves "$GCASE" --train "$KORAIL" --confidence-level 50
[ "$(head -n 1 "$TMP/out")" = "V_kmh,A_safe_mps2,A_expected_mps2,EBD_m,SBD_m,EBI_m,SBI1_m,SBI2_m,FLOI_m,W_m,P_m,I_m" ] \
  && ok "--train: csv header unchanged" || bad "--train csv header: $(head -n 1 "$TMP/out")"
[ "$(wc -l < "$TMP/out")" -eq 38 ] && ok "--train: default grid 0:180:5" || bad "--train rows: $(wc -l < "$TMP/out")"
e50=$(ebd120)
grep -q "warning: .*korail-7600-20flat.json: max_speed_kmh 180 is above the friction data" "$TMP/err" \
  && ok "BEYOND_DATA warning (KORAIL tables end at 120 km/h)" || bad "BEYOND_DATA warning: $(cat "$TMP/err")"
if grep -q "extrapolated" "$TMP/err"; then bad "extrapolation warning at 50 %: $(cat "$TMP/err")"; else ok "no extrapolation warning at 50 %"; fi
[ "$(wc -l < "$TMP/err")" -eq 1 ] && ok "KORAIL 50 %: one warning line" || bad "KORAIL 50 % stderr: $(cat "$TMP/err")"
cp "$TMP/out" "$TMP/korail50.csv"
expect_exit 0 "KORAIL 50 % again" "$BC" curves "$GCASE" --train "$KORAIL" --confidence-level 50
cmp -s "$TMP/out" "$TMP/korail50.csv" && ok "--train is reproducible (fixed seed)" || bad "--train output differs between runs"
expect_exit 0 "KORAIL 99.9999999 %" "$BC" curves "$GCASE" --train "$KORAIL" --confidence-level 99.9999999
e9=$(ebd120)
if grep -q "extrapolated" "$TMP/err"; then bad "extrapolation warning at 99.9999999 %: $(cat "$TMP/err")"; else ok "no extrapolation at 99.9999999 % (importance-sampled full stops)"; fi
echo "# KORAIL on gamma-frinp, EBD(120 km/h): 50 % $e50 m, 99.9999999 % $e9 m"
awk -v a="$e50" -v b="$e9" 'BEGIN { exit !(a > 700 && a < 2500 && b > 700 && b < 2500 && b > a) }' \
  && ok "EBD(120) 50 % $e50 m < 99.9999999 % $e9 m, both in 700..2500 m" || bad "EBD(120): 50 % '$e50', 99.9999999 % '$e9'"
expect_exit 0 "KORAIL at M_NVEBCL" "$BC" curves "$GCASE" --train "$KORAIL" --speeds 120:120:1
em=$(ebd120)
awk -v a="$e50" -v m="$em" -v b="$e9" 'BEGIN { exit !(a < m && m < b) }' \
  && ok "M_NVEBCL 99.999999 % lies between ($em m)" || bad "EBD(120) at M_NVEBCL: $em"

# Independent expectation: the EBD of the model's own steps. On flat track
# (M_NVAVADH 0, Kwet_rst 1, no reduced adhesion) A_safe = A_brake_emergency *
# Kdry_rst, so EBD(120) is the arc chain sum (u_hi - u_lo) / (A K), u = v^2/2,
# over the pieces between the keys of both step functions: exact arcs in the
# library, hence within 0.01 m (%.17g json, keys printed to 1e-9 km/h). With
# the case's gradients (-2 .. +2 permille, at most 0.02 m/s^2 against A K
# >= 0.15 m/s^2, partly cancelling) the EBD stays within 5 % of it.
sed -e 's/"gradients": \[.*\],/"gradients": [{"from_m": 0.0, "permille": 0.0}],/' "$GCASE" > "$TMP/flat.json"
grep -q '"gradients": \[{"from_m": 0.0, "permille": 0.0}\],' "$TMP/flat.json" && ok "flat variant of gamma-frinp" || bad "flat variant"
cat > "$TMP/arc.py" << 'PY'
import json, sys
d = json.load(open(sys.argv[1]))
v_kmh = float(sys.argv[2])
v0 = v_kmh / 3.6
g = d["gamma"]
a = [(s["v_from_kmh"] / 3.6, s["a_mps2"]) for s in g["emergency"]["steps"]]
k = [(s["v_from_kmh"] / 3.6, s["k"]) for s in g["kdry_rst"]]
def ev(f, v):  # "from_k < v <= from_k+1"
    val = f[0][1]
    for fr, x in f:
        if fr < v:
            val = x
    return val
cuts = sorted(set([fr for fr, _ in a + k if 0 < fr < v0] + [v0]))
lo = dist = 0.0
for hi in cuts:
    mid = 0.5 * (lo + hi)
    dist += 0.5 * (hi * hi - lo * lo) / (ev(a, mid) * ev(k, mid))
    lo = hi
ebd = [r[3] for r in d["rows"] if abs(r[0] - v_kmh) < 1e-9][0]
print("%.6f %.6f" % (dist, ebd))
PY
cat > "$TMP/keys.py" << 'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "brakecurve-curves/1" and d["train_file"] == sys.argv[2]
assert d["confidence_level_pct"] == 99.9999999 and d["kdry_extrapolated"] is False
assert d["kdry_method"] == "importance" and abs(d["kdry_target_exceed_p"] - 5e-10) < 1e-15
assert d["kdry_tail"] == "full-stops"
g = d["gamma"]
assert g["brake_position"] == "freight_P" and g["kwet_rst"] == [{"v_from_kmh": 0, "k": 1}]
assert 1 <= len(g["emergency"]["steps"]) <= 7 and g["emergency"]["steps"][0]["v_from_kmh"] == 0
assert g["emergency"]["t_build_up_s"] > 0 and len(g["kdry_rst"]) == len(g["emergency"]["steps"])
p = d["gamma_physics"]
assert p["seed"] == 1 and p["n_draws"] == 100000 and p["v_max_kmh"] == 180 and p["flags"] == ["beyond_data"]
assert len(p["kdry_rst_levels"]) == 10 and p["kdry_rst_levels"][9]["steps"] == g["kdry_rst"]
# the friction-only levels: order statistics up to 99.9 %, the Student-t
# tail model beyond (100000 draws); the deployed one refitted to full stops
tails = [lv["tail"] for lv in p["kdry_rst_levels"]]
assert tails[:4] == ["order-statistic"] * 4 and tails[4:9] == ["student-t-tail"] * 5, tails
assert tails[9] == "full-stops", tails
assert len(d["columns"]) == 12 and len(d["rows"]) == 1
PY
if command -v python3 > /dev/null; then
  for lvl in 50 99.9999999; do
    expect_exit 0 "json flat $lvl %" "$BC" curves "$TMP/flat.json" --train "$KORAIL" --confidence-level "$lvl" \
      --speeds 120:120:1 --format json
    read -r arc ebd <<< "$(python3 "$TMP/arc.py" "$TMP/out" 120)"
    awk -v a="$arc" -v e="$ebd" 'BEGIN { d = a - e; exit !(d < 0.01 && d > -0.01) }' \
      && ok "flat $lvl %: EBD(120) $ebd m = arc chain of the model $arc m (0.01 m)" || bad "flat $lvl %: EBD $ebd, arc chain $arc"
    expect_exit 0 "json $lvl %" "$BC" curves "$GCASE" --train "$KORAIL" --confidence-level "$lvl" --speeds 120:120:1 --format json
    read -r arc ebd <<< "$(python3 "$TMP/arc.py" "$TMP/out" 120)"
    awk -v a="$arc" -v e="$ebd" 'BEGIN { r = e / a; exit !(r > 0.95 && r < 1.05) }' \
      && ok "gradients $lvl %: EBD(120) $ebd m within 5 % of the arc chain $arc m" || bad "gradients $lvl %: EBD $ebd, arc chain $arc"
  done
  python3 "$TMP/keys.py" "$TMP/out" "$KORAIL" && ok "--train json: train_file, level, derived model" || bad "--train json keys"
else
  echo "# SKIP: python3 not found: EBD against the model's arc chain and the json keys not checked"
fi

# ADE 19: cast iron with the train file's spread (cv 0.06): a margin, no
# NO_STATISTICS; without the spread the train is refused (no margin could be stated)
expect_exit 0 "ADE 19" "$BC" curves "$GCASE" --train "$ADE19" --speeds 0:80:10
if grep -q "no friction law has statistics" "$TMP/err"; then bad "ADE 19 with cv: $(cat "$TMP/err")"; else ok "ADE 19 with cv: no NO_STATISTICS warning"; fi
[ "$(wc -l < "$TMP/out")" -eq 10 ] && ok "ADE 19: 9 rows" || bad "ADE 19 rows: $(wc -l < "$TMP/out")"
expect_exit 0 "ADE 19 json" "$BC" curves "$GCASE" --train "$ADE19" --speeds 50:50:1 --format json
grep -qF '"flags":[]' "$TMP/out" && grep -qF '"kdry_extrapolated":false' "$TMP/out" \
  && grep -qF '"kdry_method":"importance"' "$TMP/out" && ok "ADE 19 json: no flags, importance-sampled Kdry" || bad "ADE 19 json flags"
grep -qF '"brake_failure_p":0,"failure_strata":0' "$TMP/out" && ok "ADE 19 json: no brake failures in the derivation" \
  || bad "ADE 19 json failure keys: $(grep -o '"brake_failure_p[^}]*' "$TMP/out" | head -c 200)"
expect_exit 1 "ADE 19 without its spread" "$BC" curves "$GCASE" --train "$ADE19" --train-set vehicles[0].brake.friction.cv=0
grep -q "ade19.json: no gamma braking model.*no friction law has statistics" "$TMP/err" \
  && ok "ADE 19 without cv refused, FILE and reason named" || bad "ADE 19 without cv: $(cat "$TMP/err")"

# brake failures of the train data in the derived curve (docs/margins.md):
# ADE 19's one brake unit cannot give a curve at M_NVEBCL 99.999999 % with
# P = 1e-4 (refused, the stratum named); with four units it gives a curve
# (at 99.9 % and up to ADE 19's 80 km/h here, to keep the test short: the
# failure-free stratum and the one of one failed unit, 4e-4, sampled)
expect_exit 1 "ADE 19, brake_failure_p 1e-4, one unit" "$BC" curves "$GCASE" --train "$ADE19" --set brake_failure_p=1e-4
grep -q "ade19.json: no gamma braking model up to 180 km/h: with 1 of the train's 1 brake units failed" "$TMP/err" \
  && ok "one brake unit with failures: refused, the stratum named" || bad "one unit: $(cat "$TMP/err")"
sed -e 's/"max_speed_kmh": 180.0/"max_speed_kmh": 80.0/' "$GCASE" > "$TMP/v80.json"
expect_exit 0 "ADE 19, brake_failure_p 1e-4, four units" "$BC" curves "$TMP/v80.json" --train "$ADE19" --set brake_failure_p=1e-4 --confidence 0.999 \
  --set 'vehicles[0].brake_units=4' --speeds 50:50:1 --format json
grep -qF '"brake_failure_p":0.0001,"failure_strata":2' "$TMP/out" \
  && ok "four units: derived with the failures, 2 strata" || bad "four units: $(grep -o '"brake_failure_p[^}]*' "$TMP/out" | head -c 200)"
finish
