#!/bin/bash
# The adaptive-quality table of docs/performance.md ("Adaptive antialiasing and adaptive depth"):
# per bundled scene, three `specula sweep`s against one reference (64 spp on the fixed pattern,
# depth 8, no cut): fixed spp 1/4/16, adaptive antialiasing at two thresholds (depth 3), and depth 8
# against --min-weight 0.01. Every column the sweep reports (time, rays, RMSE, and any metric the
# sweep gains) lands in the table. Usage: scripts/adaptive_table.sh [BUILD_DIR] [OUT.md] [extra sweep flags]
set -euo pipefail
build=${1:-build}
out=${2:-adaptive-table.md}
shift $(($# < 2 ? $# : 2))
ref='--aa fixed --min-weight 0 --spp 64 --depth 8'
: >"$out"
for scene in scenes/*.osgt; do
    echo "## $(basename "$scene")" >>"$out"
    for axis in "--vary spp=1,4,16" \
                "--aa adaptive --aa-depth 3 --vary aa_threshold=0.1,0.03" \
                "--vary min_weight=0,0.01"; do
        tmp=$(mktemp --suffix .md)
        # shellcheck disable=SC2086  # the axis is several flags
        "$build/specula" sweep "$scene" --depth 8 $axis --reference "$ref" --quiet --out "$tmp" "$@" >/dev/null
        cat "$tmp" >>"$out"
        echo >>"$out"
        rm -f "$tmp"
    done
done
echo "wrote $out"
