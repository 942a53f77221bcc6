#!/bin/bash
# The budget-accuracy table of docs/performance.md ("How the budget chooses"): every bundled scene
# (scenes/*.osgt) rendered with `specula render --budget-ms B` at its default size for a few budgets,
# one row each: budget, predicted and measured wall time, the CPU time the model predicted and the
# render used, the probe's wall ms per CPU ms, the chosen settings and the predicted RMSE. The load
# average is printed before and after: the wall-clock figures mean nothing without it.
# Usage: scripts/budget_table.sh [BUILD_DIR] [OUT.md] [BUDGETS (default "20 50 200")] [extra render flags]
# The calibrations go to a fresh cache (so their time is in the table) unless SPECULA_CACHE_DIR is set.
set -euo pipefail
build=${1:-build}
out=${2:-budget-table.md}
budgets=${3:-20 50 200}
shift $(($# < 3 ? $# : 3))
py=/usr/bin/python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export SPECULA_CACHE_DIR=${SPECULA_CACHE_DIR:-$work/cache}
{
    echo "load before: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
    echo
    echo "| scene | budget [ms] | predicted [ms] | measured [ms] | measured / budget | predicted CPU [ms] | measured CPU [ms] | probe wall/CPU | load | calibration [s] | chosen | predicted RMSE |"
    echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|"
} >"$out"
for scene in scenes/*.osgt; do
    for b in $budgets; do
        # shellcheck disable=SC2068  # extra flags are several words
        "$build/specula" render "$scene" --quiet --budget-ms "$b" --out "$work/b.png" --timings "$work/b.json" "$@" \
            >/dev/null 2>"$work/err" || { cat "$work/err" >&2; exit 1; }
        "$py" - "$scene" "$work/b.json" >>"$out" <<'EOF'
import json, os, sys
scene, path = sys.argv[1], sys.argv[2]
j = json.load(open(path))
c = j["chosen"]
sampling = (f"adaptive {c['aa_threshold']:g}/{c['aa_depth']}" if c["aa"] == "adaptive" else f"spp {c['spp']}")
chosen = (f"depth {c['depth']}, {sampling}, mip {c['mip']}, cull {c['cull_threshold']:g}, "
          f"min weight {c['min_weight']:g}")
if not j["budget_fits"]:
    chosen = "**nothing fits**, cheapest: " + chosen
cal = j["budget_calibration"]
s = j
print(f"| {os.path.basename(scene)} {s['width']}x{s['height']} | {j['budget_ms']:g} | {j['predicted_ms']:.1f} | "
      f"{j['measured_ms']:.1f} | {j['measured_ms'] / j['budget_ms']:.2f} | {j['predicted_cpu_ms']:.1f} | "
      f"{j['measured_cpu_ms']:.1f} | {j['budget_probe']['wall_per_cpu']:.3f} | {j['load_average']:.2f} | "
      f"{'cached' if cal['cached'] else format(cal['seconds'], '.1f')} | {chosen} | {j['predicted_error']:.4f} |")
EOF
    done
done
{
    echo
    echo "load after: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
} >>"$out"
echo "wrote $out"
