#!/usr/bin/env bash
# DDS Security on loopback (docs/security.md): brakecurved secured with the
# test PKI (scripts/make-test-pki) takes DDS inputs; `bcurve feed --dds
# --security gateway` feeds a KORAIL run at 30 km/h from 1850 m.
#   1. Intruders cannot change what the daemon applies: an unauthenticated
#      participant, the sensor gateway's identity (authenticated, no grant
#      for MovementAuthority/TrainData) and an authenticated identity with a
#      grant forged under another permissions CA each try an MA with EoA
#      1e6 m and release 20 km/h and a lambda TrainData; the record's applied
#      values (release speed, target, braking model, accepted MA/TrainData)
#      equal those of a run without them.
#   2. The authorised trackside publisher's MA and TrainData are applied.
#   3. Fake SupervisionLimits (unauthenticated, forged grant, the gateway's
#      identity) do not reach a subscriber with the display's identity;
#      the daemon's identity's do.
#   4. A missing or invalid document makes the daemon refuse to start.
# Usage: run-dds-security-tests.sh BRAKECURVED BCURVE SOURCE_DIR DOMAIN PUB_INPUTS PUB_LIMITS
set -u
D="$1"
BC="$2"
SRC="$3"
DOMAIN="$4"
PUB="$5"
PUBL="$6"
. "$SRC/tests/cli/lib.sh"
scratch_dir
dds_loopback bc-daemon-dds-security

PKI="$TMP/pki"
"$SRC/scripts/make-test-pki" "$PKI" --domains "$DOMAIN-$DOMAIN" > /dev/null 2> "$TMP/pki.err" \
  && ok "make-test-pki made the test PKI" || bad "make-test-pki: $(cat "$TMP/pki.err")"
for r in daemon trackside gateway display; do
  for f in identity_ca.pem cert.pem key.pem permissions_ca.pem governance.p7s permissions.p7s; do
    [ -s "$PKI/$r/$f" ] || bad "$r/$f missing"
  done
done
grep -q '<topic>brakecurve/MovementAuthority</topic>' "$PKI/trackside/permissions.xml" \
  && ! grep -q '<subscribe>' "$PKI/trackside/permissions.xml" \
  && ! grep -q '<publish>' "$PKI/display/permissions.xml" \
  && ! grep -q 'MovementAuthority' "$PKI/gateway/permissions.xml" \
  && ok "grants: trackside publishes MA, display only subscribes, gateway has no MA" \
  || bad "grants are not as documented"

# A forged identity: the gateway's certificate (authenticated by the real
# identity CA) with a grant for every input and output, signed by a rogue
# permissions CA that it trusts itself.
F="$TMP/forged"
mkdir -p "$F"
openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$F/rogue_key.pem" 2> /dev/null
openssl req -x509 -new -key "$F/rogue_key.pem" -subj "/C=DE/O=intruder/CN=rogue permissions CA" -days 30 \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,digitalSignature" \
  -out "$F/permissions_ca.pem"
sed -e 's|<topic>brakecurve/SpeedPosition</topic>|&<topic>brakecurve/MovementAuthority</topic><topic>brakecurve/TrainData</topic><topic>brakecurve/SupervisionLimits</topic><topic>brakecurve/Health</topic>|' \
  "$PKI/gateway/permissions.xml" > "$F/permissions.xml"
openssl smime -sign -text -in "$F/permissions.xml" -out "$F/permissions.p7s" -signer "$F/permissions_ca.pem" -inkey "$F/rogue_key.pem"
openssl smime -sign -text -in "$PKI/governance.xml" -out "$F/governance.p7s" -signer "$F/permissions_ca.pem" -inkey "$F/rogue_key.pem"
cp "$PKI/gateway/identity_ca.pem" "$PKI/gateway/cert.pem" "$PKI/gateway/key.pem" "$F/"
[ -s "$F/permissions.p7s" ] && ok "forged grant signed by a rogue CA" || bad "could not forge the grant"

# the demo's configuration with DDS inputs, secured with the daemon's identity
demo_dds_conf "$SRC" "$DOMAIN" "$TMP/dds.conf"
sed -e "s|\"domain\": $DOMAIN}|\"domain\": $DOMAIN, \"security\": {\"dir\": \"$PKI/daemon\"}}|" "$TMP/dds.conf" > "$TMP/sec.conf"
grep -q '"security"' "$TMP/sec.conf" && ok "configuration with dds.security" || bad "no dds.security in $(cat "$TMP/sec.conf")"
"$BC" stop --train "$SRC/sim-feeds/trains/korail-7600-20flat.json" --v0-kmh 30 --brake emergency \
  --trace "$TMP/k30.csv" > /dev/null

# run NAME CYCLES: the secured daemon fed by the gateway; "$@" after the
# first record, in the background (their exit codes in $TMP/NAME.rc.*)
run() {
  local name="$1" cycles="$2"
  shift 2
  "$D" --config "$TMP/sec.conf" --record "$TMP/$name.jsonl" --cycles "$cycles" > "$TMP/$name.d.out" 2> "$TMP/$name.d.err" &
  local d_pid=$!
  pids+=($d_pid)
  "$BC" feed "$TMP/k30.csv" --dds --security "$PKI/gateway" --train-id demo --domain "$DOMAIN" \
    --cruise-s 60 --start-m 1850 > "$TMP/$name.feed.out" 2> "$TMP/$name.feed.err" &
  local f_pid=$!
  pids+=($f_pid)
  for _ in $(seq 600); do [ -s "$TMP/$name.jsonl" ] && break; sleep 0.1; done
  sleep 1
  "$@"
  wait "$d_pid"
  local rc=$?
  kill "$f_pid" 2> /dev/null
  [ "$rc" -eq 0 ] && ok "$name: secured daemon ran $cycles cycles" || bad "$name: daemon exit $rc: $(cat "$TMP/$name.d.err")"
}

# What the daemon applied: release speeds (once it has odometry), target
# locations, braking models (in order, repeats folded) and the accepted MA /
# TrainData counts.
applied() {
  local r="$1"
  echo "release $(grep '"topic":"SupervisionLimits"' "$r" | grep -o '"v_release_mps":[^,]*' | cut -d: -f2 | grep -v null | uniq | tr '\n' ' ')"
  echo "targets $(grep '"topic":"SupervisionLimits"' "$r" | grep '"safe_reason":"none"' \
    | sed -e 's/.*"front_m":\([^,]*\),.*"target_distance_m":\([^,]*\),.*/\1 \2/' \
    | awk '$2 != "null" { printf "%.3f\n", $1 + $2 }' | uniq | tr '\n' ' ')"
  echo "models $(grep '"topic":"BrakingCurves"' "$r" | grep -o '"model_source":"[a-z]*"' | cut -d'"' -f4 | uniq | tr '\n' ' ')"
  local h
  h="$(grep '"topic":"Health"' "$r" | tail -n 1)"
  echo "ma $(echo "$h" | grep -o '"movement_authority":{"accepted":[0-9]*' | grep -o '[0-9]*$')"
  echo "td $(echo "$h" | grep -o '"train_data":{"accepted":[0-9]*' | grep -o '[0-9]*$')"
  echo "odometry_fed $(echo "$h" | grep -o '"speed_position":{"accepted":[0-9]*' | grep -o '[0-9]*$' | awk '{ print ($1 > 20) ? "yes" : "no" }')"
}

# --- 1. baseline, then the same run with the three intruders
run baseline 60 true
applied "$TMP/baseline.jsonl" > "$TMP/baseline.applied"
grep -q '^odometry_fed yes' "$TMP/baseline.applied" && ok "the gateway's odometry is applied (secured feed)" \
  || bad "secured feed not applied: $(tr '\n' ';' < "$TMP/baseline.applied") $(cat "$TMP/baseline.feed.err")"
grep -q '^ma 0$' "$TMP/baseline.applied" && grep -q '^models physics $' "$TMP/baseline.applied" \
  && ok "baseline: the configuration's MA and braking model" || bad "baseline: $(tr '\n' ';' < "$TMP/baseline.applied")"

intruders() {
  "$PUB" --domain "$DOMAIN" --train-id demo --gap-s 0.3 --match-timeout-s 4 ma-eoa-1e6 td-lambda-150 \
    > "$TMP/i.unauth.out" 2> "$TMP/i.unauth.err"
  echo $? > "$TMP/i.unauth.rc"
}
intruders_all() {
  intruders &
  local u_pid=$!
  "$PUB" --domain "$DOMAIN" --train-id demo --security "$PKI/gateway" --gap-s 0.3 --match-timeout-s 4 \
    ma-eoa-1e6 td-lambda-150 > "$TMP/i.gateway.out" 2> "$TMP/i.gateway.err"
  echo $? > "$TMP/i.gateway.rc"
  "$PUB" --domain "$DOMAIN" --train-id demo --security "$F" --gap-s 0.3 --match-timeout-s 4 \
    ma-eoa-1e6 td-lambda-150 > "$TMP/i.forged.out" 2> "$TMP/i.forged.err"
  echo $? > "$TMP/i.forged.rc"
  wait "$u_pid"
}
run attacked 70 intruders_all
applied "$TMP/attacked.jsonl" > "$TMP/attacked.applied"
[ "$(cat "$TMP/i.unauth.rc")" = 1 ] && grep -q 'no reader matched' "$TMP/i.unauth.err" \
  && ok "unauthenticated publisher: the daemon's readers never match it" || bad "unauthenticated: rc $(cat "$TMP/i.unauth.rc"), $(cat "$TMP/i.unauth.out" "$TMP/i.unauth.err")"
[ "$(cat "$TMP/i.gateway.rc")" = 1 ] && grep -q 'open: Permission denied' "$TMP/i.gateway.err" \
  && ok "gateway identity: no MovementAuthority writer without a grant" || bad "gateway: rc $(cat "$TMP/i.gateway.rc"), $(cat "$TMP/i.gateway.out" "$TMP/i.gateway.err")"
[ "$(cat "$TMP/i.forged.rc")" = 1 ] && grep -q 'no reader matched' "$TMP/i.forged.err" \
  && ok "forged grant: the daemon refuses the participant" || bad "forged: rc $(cat "$TMP/i.forged.rc"), $(cat "$TMP/i.forged.out" "$TMP/i.forged.err")"
if diff "$TMP/baseline.applied" "$TMP/attacked.applied" > "$TMP/diff"; then
  ok "the intruders changed nothing the daemon applies ($(tr '\n' ';' < "$TMP/attacked.applied"))"
else
  bad "applied values differ from the run without intruders: $(tr '\n' ' ' < "$TMP/diff")"
fi

# --- 2. the authorised trackside publisher
trackside() {
  "$PUB" --domain "$DOMAIN" --train-id demo --security "$PKI/trackside" --gap-s 0.5 --match-timeout-s 20 \
    ma-eoa-2000 td-lambda-150 > "$TMP/t.out" 2> "$TMP/t.err"
  echo $? > "$TMP/t.rc"
}
run trackside 60 trackside
applied "$TMP/trackside.jsonl" > "$TMP/trackside.applied"
[ "$(cat "$TMP/t.rc")" = 0 ] && ok "trackside identity publishes MA and TrainData" || bad "trackside: $(cat "$TMP/t.err")"
grep -q '^release 4.166666666666667 5.5555555555555554 $' "$TMP/trackside.applied" \
  && grep -q '^targets 2000.000 $' "$TMP/trackside.applied" && grep -q '^models physics lambda $' "$TMP/trackside.applied" \
  && grep -q '^ma 1$' "$TMP/trackside.applied" && grep -q '^td 1$' "$TMP/trackside.applied" \
  && ok "the trackside MA (EoA 2000 m, release 20 km/h) and TrainData (lambda) are applied" \
  || bad "trackside not applied: $(tr '\n' ';' < "$TMP/trackside.applied")"

# --- 3. fake SupervisionLimits do not reach the display
"$BC" watch --domain "$DOMAIN" --train-id demo --security "$PKI/display" --count 1 --timeout-s 12 \
  > "$TMP/w.out" 2> "$TMP/w.err" &
w_pid=$!
pids+=($w_pid)
sleep 1
"$PUBL" --domain "$DOMAIN" --train-id demo intervention > "$TMP/l1.out" 2> "$TMP/l1.err" &
l1=$!
"$PUBL" --domain "$DOMAIN" --train-id demo --security "$F" intervention > "$TMP/l2.out" 2> "$TMP/l2.err" &
l2=$!
"$PUBL" --domain "$DOMAIN" --train-id demo --security "$PKI/gateway" intervention > "$TMP/l3.out" 2> "$TMP/l3.err"
l3rc=$?
wait "$l1"; l1rc=$?
wait "$l2"; l2rc=$?
wait "$w_pid"; wrc=$?
[ "$l1rc" = 1 ] && [ "$l2rc" = 1 ] && grep -q 'no reader matched' "$TMP/l1.err" && grep -q 'no reader matched' "$TMP/l2.err" \
  && ok "unauthenticated and forged SupervisionLimits writers match no reader" || bad "fake limits writers: $l1rc $l2rc $(cat "$TMP/l1.err" "$TMP/l2.err")"
[ "$l3rc" = 1 ] && grep -q 'open: Permission denied' "$TMP/l3.err" \
  && ok "the gateway's identity has no SupervisionLimits writer" || bad "gateway limits writer: $l3rc $(cat "$TMP/l3.out" "$TMP/l3.err")"
[ "$wrc" = 1 ] && [ ! -s "$TMP/w.out" ] && ok "the display's subscriber received no fake limits" \
  || bad "display got: $(cat "$TMP/w.out" "$TMP/w.err")"
"$BC" watch --domain "$DOMAIN" --train-id demo --security "$PKI/display" --count 2 --timeout-s 20 \
  > "$TMP/w2.out" 2> "$TMP/w2.err" &
w_pid=$!
pids+=($w_pid)
sleep 1
"$PUBL" --domain "$DOMAIN" --train-id demo --security "$PKI/daemon" normal warning > "$TMP/l4.out" 2> "$TMP/l4.err"
wait "$w_pid"
wrc=$?
[ "$wrc" = 0 ] && grep -q 'cycle 2: warning' "$TMP/w2.out" \
  && ok "the daemon identity's limits reach the display" || bad "display with the daemon's limits: $wrc $(cat "$TMP/w2.out" "$TMP/w2.err" "$TMP/l4.err")"

# --- 4. a missing or invalid document: no start
# refuse NAME SED_EXPR MESSAGE: the configuration edited by SED_EXPR must
# make the daemon exit 1 before any cycle, naming MESSAGE on stderr
refuse() {
  sed -e "$2" "$TMP/sec.conf" > "$TMP/$1.conf"
  "$D" --config "$TMP/$1.conf" --record "$TMP/$1.jsonl" --cycles 5 > "$TMP/$1.out" 2> "$TMP/$1.err"
  local rc=$?
  if [ "$rc" -eq 1 ] && [ ! -s "$TMP/$1.jsonl" ] && grep -q "$3" "$TMP/$1.err"; then
    ok "$1: the daemon refuses to start ($(grep -m 1 "$3" "$TMP/$1.err" | cut -c1-160))"
  else
    bad "$1: exit $rc, $(wc -l < "$TMP/$1.jsonl" 2> /dev/null) records, stderr: $(cat "$TMP/$1.err")"
  fi
}
sec="\"security\": {\"dir\": \"$PKI/daemon\""
refuse missing-governance "s|$sec|&, \"governance\": \"$TMP/none.p7s\"|" "dds.security.governance: $TMP/none.p7s: No such file"
refuse key-as-certificate "s|$sec|&, \"identity_certificate\": \"$PKI/daemon/key.pem\"|" "dds.security.identity_certificate: .*not a PEM certificate"
refuse unsigned-permissions "s|$sec|&, \"permissions\": \"$PKI/daemon/permissions.xml\"|" "dds.security.permissions: .*not an S/MIME signed document"
refuse governance-by-rogue-ca "s|$sec|&, \"governance\": \"$F/governance.p7s\"|" "DDS Security: Cyclone DDS refused"
sed -e 's|brakecurve daemon|brakecurve demon|' "$PKI/daemon/permissions.p7s" > "$TMP/tampered.p7s"
refuse tampered-permissions "s|$sec|&, \"permissions\": \"$TMP/tampered.p7s\"|" "DDS Security: Cyclone DDS refused"
refuse other-identity-permissions "s|$sec|&, \"permissions\": \"$PKI/trackside/permissions.p7s\"|" "DDS Security: Cyclone DDS refused"
# the tools: a bundle folder without the documents is a clear error (exit 1)
expect_exit 1 "bcurve watch --security without documents" "$BC" watch --domain "$DOMAIN" --security "$TMP/nothing" --count 1
grep -q "^bcurve watch: --security $TMP/nothing: dds.security.identity_ca: $TMP/nothing/identity_ca.pem: No such file" "$TMP/err" \
  && ok "watch names the missing document" || bad "watch: $(cat "$TMP/err")"
expect_exit 1 "bcurve feed --dds --security without documents" "$BC" feed "$TMP/k30.csv" --dds --domain "$DOMAIN" --security "$TMP/badbundle"
grep -q "dds.security.identity_ca: $TMP/badbundle/identity_ca.pem: No such file" "$TMP/err" \
  && ok "feed names the missing document" || bad "feed: $(cat "$TMP/err")"
finish
