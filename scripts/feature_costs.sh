#!/bin/bash
# What each GL feature costs on its own scene (docs/performance.md, "What each GL feature costs on its
# own scene"): the feature scene against copies of it without one feature each (specula_feature_strip),
# all in one `specula bench` per round, rounds repeated; the tracer's render CPU, median over rounds of
# each round's median, and its ratio to the scene without the feature. The same binary renders every
# variant, so only the scene differs. Usage: scripts/feature_costs.sh [BUILD_DIR] [OUT.md] [ROUNDS]
set -euo pipefail
build=${1:-build}
out=${2:-feature-costs.md}
rounds=${3:-5}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
common='--accel embree --threads 1 --width 510 --height 302 --repeat 5 --quiet'

# scene, its bench view flags, then "LABEL=FEATURES" variants (FEATURES as --without takes them)
measure() {
    local scene=$1 view=$2
    shift 2
    local files=("$scene") labels=("all features")
    for v in "$@"; do
        local f="$dir/$(basename "$scene" .osgt)-${v%%=*}.osgb"
        "$build/specula_feature_strip" "$scene" --without "${v#*=}" --out "$f"
        files+=("$f")
        labels+=("${v%%=*}")
    done
    for r in $(seq "$rounds"); do
        # shellcheck disable=SC2086  # the flags are several words
        "$build/specula" bench "${files[@]}" $common $view --out "$dir/round-$(basename "$scene")-$r.json" >/dev/null
    done
    /usr/bin/python3 - "$scene" "$dir" "$rounds" "${labels[@]}" >>"$out" <<'PY'
import json, statistics, sys, os
scene, d, rounds, labels = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
per = [[] for _ in labels]
for r in range(1, rounds + 1):
    rows = json.load(open(os.path.join(d, f"round-{os.path.basename(scene)}-{r}.json")))["rows"]
    for i, row in enumerate(rows):
        per[i].append(row["render_cpu_s"]["median"])
med = [statistics.median(p) for p in per]
print(f"### {os.path.basename(scene)}\n")
print("| variant | render CPU [ms] (median of rounds; min–max) | the full scene's over this |")
print("|---|---:|---:|")
for lab, m, p in zip(labels, med, per):
    print(f"| {lab} | {m*1e3:.2f} ({min(p)*1e3:.2f}–{max(p)*1e3:.2f}) | {med[0]/m:.3f}× |")
print()
PY
}

{
    echo "Render CPU of the tracer (embree, 1 thread, 510×302, bench --repeat 5, $rounds rounds); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo
} >"$out"
measure scenes/texture-units.osgt "--eye 0.3,-4.2,2.0 --center 0.3,0.6,0.8 --mip trilinear" \
    "without texgen units=texgen" "without units 1 and up=units" "without texgen units and units 1 and up=texgen,units" \
    "without textures=textures"
measure scenes/fragment-state.osgt "" \
    "without blending=blend" "without the alpha test=alpha-test" "without fog=fog" \
    "without blending, alpha test and fog=blend,alpha-test,fog"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >>"$out"
echo "wrote $out"
