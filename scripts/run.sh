#!/usr/bin/env bash
# Quick start (a): set up, build in Release, render the bundled default scene
# and print the timing table. Extra arguments go to `specula render`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
mkdir -p out
./build/specula render scenes/mirror-lights.osgt --out out/mirror-lights.png --timings out/mirror-lights.json "$@"
echo "image: out/mirror-lights.png   timings: out/mirror-lights.json"
