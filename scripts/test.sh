#!/usr/bin/env bash
# Quick start (b): set up, build, and run every test (GUI tests under Xvfb).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
cd build
# GUI tests need an X display; xvfb-run gives them one (no GPU: Mesa llvmpipe).
rc=0
xvfb-run -a -s "-screen 0 1280x800x24" ctest --output-on-failure -j"$(nproc)" --timeout 600 || rc=$?
# Every skipped test with the reason it gave (a skip without one fails the run).
bash ../scripts/list_skips.sh . || rc=$((rc ? rc : 1))
[ "$rc" = 0 ] || exit "$rc"
# Sanitizer builds, the fuzzer and the soak (docs/hardening.md): CI only, they take ~35 minutes.
if [ "${SPECULA_CI_HARDENING:-0}" = 1 ]; then
  cd ..
  bash scripts/ci_hardening.sh
fi
