#!/usr/bin/env bash
# Lists the tests the last ctest run skipped, each with the reason the test
# gave (the line after gtest's "Skipped"), from build/Testing/Temporary/LastTest.log.
# Exits 1 when a test skipped without saying why.
# Usage: scripts/list_skips.sh [BUILD_DIR]
set -euo pipefail
build="${1:-$(dirname "$0")/../build}"
log="$build/Testing/Temporary/LastTest.log"
if [ ! -f "$log" ]; then
  echo "list_skips: no $log (run ctest first)" >&2
  exit 2
fi
awk '
  /^[0-9]+\/[0-9]+ Test: / { name = $0; sub(/^[0-9]+\/[0-9]+ Test: /, "", name); grab = 0; reason = ""; next }
  grab && /^\[  SKIPPED \]/ { grab = 0 }
  grab && !/^\[  SKIPPED \]/ { line = $0; gsub(/^[ \t]+|[ \t]+$/, "", line); if (line != "") reason = (reason == "" ? line : reason " " line); next }
  /: Skipped$/ { grab = 1; next }
  /^\[  SKIPPED \] / && name != "" { skipped[name] = (reason == "" ? "-" : reason); order[++n] = name; name = "" }
  END {
    unexplained = 0
    printf "---- skipped tests: %d ----\n", n
    for (i = 1; i <= n; ++i) {
      r = skipped[order[i]]
      if (r == "-") { r = "NO REASON GIVEN"; ++unexplained }
      printf "  %s: %s\n", order[i], r
    }
    if (unexplained) { printf "%d test(s) skipped without a reason\n", unexplained; exit 1 }
  }' "$log"
