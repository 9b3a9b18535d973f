#!/usr/bin/env bash
# scripts/check-layers finds what it is there for: on a copy of lib/ and
# docs/ it passes as shipped and fails, naming the place, on an upward
# include, a private header used outside its folder, a dependency header
# a layer may not use, a circle in the rule table, a target linking a layer
# above it and a folder without a row.
# usage: run-layer-check-tests.sh SOURCE_DIR
set -u
SRC="$1"
CHECK="$SRC/scripts/check-layers"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
fails=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fails=$((fails + 1)); }

fresh() {
  rm -rf "$TMP/tree"
  mkdir -p "$TMP/tree"
  cp -r "$SRC/lib" "$SRC/docs" "$TMP/tree/"
}

# expect_violation NAME PATTERN: the check fails and prints PATTERN.
expect_violation() {
  if python3 "$CHECK" "$TMP/tree" > "$TMP/out" 2>&1; then
    bad "$1: the check passed"
  elif grep -q -- "$2" "$TMP/out"; then
    ok "$1"
  else
    bad "$1: no '$2' in: $(cat "$TMP/out")"
  fi
}

fresh
if python3 "$CHECK" "$TMP/tree" > "$TMP/out" 2>&1; then ok "the shipped layers pass"; else bad "shipped: $(cat "$TMP/out")"; fi

fresh
sed -i '0,/#include "stats\/rng.h"/s//#include "stats\/rng.h"\n#include "physics\/train.h"/' "$TMP/tree/lib/stats/rng.c"
expect_violation "upward include" 'lib/stats/rng.c:3: #include "physics/train.h": lib/stats may not use lib/physics'

fresh
sed -i '0,/#include "io\/timeline.h"/s//#include "io\/timeline.h"\n#include "etcs\/context_internal.h"/' "$TMP/tree/lib/io/timeline.c"
expect_violation "private header" 'lib/io/timeline.c:3: #include "etcs/context_internal.h": a private header of lib/etcs'

fresh
sed -i '0,/#include "stats\/rng.h"/s//#include "stats\/rng.h"\n#include <jansson.h>/' "$TMP/tree/lib/stats/rng.c"
expect_violation "dependency header" 'lib/stats/rng.c:3: #include <jansson.h>: lib/stats may not use <jansson.h>'

fresh
sed -i 's/^| `lib\/stats` | `bc_stats` | |/| `lib\/stats` | `bc_stats` | etcs |/' "$TMP/tree/docs/architecture.md"
expect_violation "circle in the table" 'a circle between library folders: .*stats'

fresh
sed -i 's/target_link_libraries(bc_physics PUBLIC bc_stats m)/target_link_libraries(bc_physics PUBLIC bc_stats bc_etcs m)/' "$TMP/tree/lib/CMakeLists.txt"
expect_violation "target links upwards" 'bc_physics links bc_etcs: lib/physics may not use lib/etcs'

fresh
mkdir "$TMP/tree/lib/newlayer" && echo 'int bc_new(void);' > "$TMP/tree/lib/newlayer/new.h"
expect_violation "folder without a row" 'lib/newlayer: a library folder without a row'

[ "$fails" -eq 0 ] || { echo "$fails check(s) failed"; exit 1; }
echo "all layer-check tests passed"
