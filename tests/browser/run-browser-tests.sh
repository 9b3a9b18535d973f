#!/usr/bin/env bash
# ctest entry of the browser test (display.test.js): skipped (exit 77, ctest
# "Skipped") and saying why when node, Debian's /usr/bin/chromium or the
# npm-installed playwright-core (npm ci in tests/browser) is missing.
# Usage: run-browser-tests.sh BRAKECURVED BCURVE SOURCE_DIR DOMAIN OUTDIR
set -u
HERE="$(cd "$(dirname "$0")" && pwd)"
if ! command -v node > /dev/null; then
  echo "SKIP: node not installed (Debian nodejs)"
  exit 77
fi
exec node "$HERE/display.test.js" "$@"
