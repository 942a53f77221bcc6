#!/usr/bin/env bash
# The mutation check (docs/testing.md): builds the engine once with the deliberate bugs of
# core/base/mutant.h compiled in (-DSPECULA_MUTANTS=ON, in build-mutants/), runs the test
# subset below with no mutant (it must pass), then once per mutant with SPECULA_MUTANT=name,
# and prints which tests killed each mutant and which mutants survived (the subset passed
# with the bug on). Exits 0 when every mutant is killed, 1 otherwise.
#
# Usage: scripts/mutants.sh [--check-list] [MUTANT...]
#   MUTANT...     run only these (default: all of MUTANTS below)
#   --check-list  only check that MUTANTS and the SPECULA_MUTANT("...") hooks in the
#                 sources name the same set (CTest Mutants.ListMatchesTheHooks)
# Environment: BUILD (default build-mutants), JOBS (build jobs and test shards, default 2),
#              SPECULA_MODELS_DIR (passed to CMake when set).
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

# Every deliberate bug, by the name its hook tests for.
MUTANTS=(
  light-no-attenuation        # GL attenuation 1/(kc + kl d + kq d^2) dropped
  light-ambient-unattenuated  # a light's ambient term not scaled by attenuation and spot
  spot-no-exponent            # spot exponent ignored inside the cone
  light-zero-pow-zero         # GL's 0^0 = 1 in the lighting exponent becomes 0
  fresnel-no-p                # exact Fresnel without the p-polarised term
  schlick-dense-side-angle    # Schlick from the dense side uses the incident angle
  refract-eta-inverted        # Snell's ratio n1/n2 inverted
  mirror-untinted             # mirror reflection not weighted by the reflective colour
  offset-none                 # secondary and shadow rays start on the surface (no offset)
  wrap-mirror-as-repeat       # MIRRORED_REPEAT does not mirror odd periods
  bilinear-no-half-texel      # LINEAR filter without GL's half-texel shift
  mip-lambda-plus-one         # the ray-cone level of detail one level too coarse
  texenv-decal-ignores-alpha  # DECAL on RGBA ignores the texel alpha
  combine-rgb-scale-ignored   # TexEnvCombine without its RGB_SCALE
  cull-spot-reads-backfacing  # the spot-cone culling rule reads the back-facing switch
  embree-uv-swapped           # Embree's hit barycentrics mapped u <-> v
  osg-uv-swapped              # the OSG accelerators' hit barycentrics mapped u <-> v
  inspect-noncaster-blocks    # the inspector's shadow diagnosis stops at castShadow 0 surfaces
  inspect-diffuse-untransmitted  # the inspector's diffuse term without the glass shadow's tint
  cull-threshold-ignores-spot # the approximate culling threshold leaves out the spot factor
  twosided-normal-unflipped   # two-sided lighting shades a back face with the unflipped normal
  shadow-glass-untinted       # tinted glass shadows let the light through untinted
  separate-specular-ignored   # GL_SEPARATE_SPECULAR_COLOR treated as a single colour
  aniso-taps-uncentred        # the anisotropic taps shifted half a step along the major axis
  texenv-blend-intensity-alpha  # BLEND on INTENSITY textures takes the modulated alpha
  nearest-no-edge-rule        # NEAREST without GL's i = N-1 at s = 1 exactly
  mip-nearest-level-up        # NEAREST_MIPMAP picks the next coarser level
  osg-prim-neighbour          # the OSG accelerators map a primitive to its neighbouring triangle
)

# The subset: the engine's unit and image tests that run in about a minute on two cores
# (no CLI hardening, fuzz catalogue, soak, sweep, bench, POV-Ray or model tests).
FILTER='Accel.*:Aov.*:Culling.*:BenchCulling.EachRule*:Extract.*:Camera.*:GlassScene.*:Inspect.*:Lighting.*'
FILTER+=':Mirror.*:Shadow.*:RayOffset.*:Fresnel.*:Refraction.*:ExtremeCases.*:TextureMip.*:TextureWrap.*'
FILTER+=':TextureEnv.*:TextureFormats.*:AllScenes/InspectScene.*:Lighting/ColorModeTest.*:Scales/NoAcne.*'
FILTER+=':Smoke.*:BundledScenes/ReferenceImage.*:TexUnits.*'

hooks() {
  grep -rhoE --exclude=mutant.h 'SPECULA_MUTANT\("[a-z0-9-]+"\)' "$root/core" "$root/eval" "$root/app" 2>/dev/null |
    sed -E 's/.*\("([^"]+)"\)/\1/' | sort -u
}

if [ "${1:-}" = "--check-list" ]; then
  listed=$(printf '%s\n' "${MUTANTS[@]}" | sort -u)
  found=$(hooks)
  missing=$(comm -23 <(echo "$listed") <(echo "$found"))
  unlisted=$(comm -13 <(echo "$listed") <(echo "$found"))
  status=0
  [ -n "$missing" ] && { echo "mutants.sh lists mutants with no hook in the sources: $(echo $missing)"; status=1; }
  [ -n "$unlisted" ] && { echo "hooks missing from the MUTANTS list in mutants.sh: $(echo $unlisted)"; status=1; }
  [ "$status" = 0 ] && echo "mutants: ${#MUTANTS[@]} listed, the same ${#MUTANTS[@]} hooked"
  exit $status
fi

selected=("$@")
[ ${#selected[@]} -eq 0 ] && selected=("${MUTANTS[@]}")
for m in "${selected[@]}"; do
  printf '%s\n' "${MUTANTS[@]}" | grep -qx -- "$m" || { echo "mutants.sh: unknown mutant '$m'" >&2; exit 2; }
done

build="${BUILD:-$root/build-mutants}"
jobs="${JOBS:-2}"
start=$(date +%s)
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
models=()
[ -n "${SPECULA_MODELS_DIR:-}" ] && models=(-DSPECULA_MODELS_DIR="$SPECULA_MODELS_DIR")
echo "== building the mutants build in $build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSPECULA_MUTANTS=ON -DSPECULA_BUILD_GUI=OFF \
  -DSPECULA_BUILD_BENCH=OFF "${launcher[@]}" "${models[@]}" > /dev/null || exit 1
cmake --build "$build" -j"$jobs" --target specula specula_tests > "$build/mutants-build.log" 2>&1 ||
  { tail -30 "$build/mutants-build.log"; echo "mutants.sh: the build failed"; exit 1; }
logs="$build/mutant-logs"
mkdir -p "$logs"

# Runs the subset in $jobs shards with SPECULA_MUTANT=$1 (empty: none). Prints the failed
# tests (or "crashed"); returns 0 when every shard passed.
run_subset() {
  local mutant="$1" tag="${1:-none}" i pids=() rc=0
  for ((i = 0; i < jobs; ++i)); do
    (cd "$build" && SPECULA_MUTANT="$mutant" OSG_NOTIFY_LEVEL=FATAL GTEST_TOTAL_SHARDS="$jobs" GTEST_SHARD_INDEX="$i" \
      tests/specula_tests --gtest_filter="$FILTER" --gtest_brief=1 > "$logs/$tag.$i.log" 2>&1) &
    pids+=($!)
  done
  for i in "${!pids[@]}"; do
    if ! wait "${pids[$i]}"; then
      rc=1
      grep -q '^\[==========\] .* ran\.' "$logs/$tag.$i.log" || echo "crashed(shard $i)"
    fi
  done
  cat "$logs/$tag".*.log | sed -nE 's/^\[  FAILED  \] ([A-Za-z0-9_/]+\.[A-Za-z0-9_/]+).*/\1/p' | sort -u
  return $rc
}

echo "== the subset without a mutant"
t0=$(date +%s)
if ! failed=$(run_subset ""); then
  echo "the subset fails without a mutant (fix that first):"
  echo "$failed" | sed 's/^/  /'
  exit 1
fi
echo "   passes ($(($(date +%s) - t0)) s)"

survivors=()
printf '\n| mutant | result | seconds | tests that failed |\n| --- | --- | --- | --- |\n'
for m in "${selected[@]}"; do
  t0=$(date +%s)
  if failed=$(run_subset "$m"); then
    survivors+=("$m")
    printf '| %s | SURVIVED | %d | - |\n' "$m" "$(($(date +%s) - t0))"
  else
    n=$(echo "$failed" | grep -c .)
    shown=$(echo "$failed" | head -4 | paste -sd ' ' | sed 's/ /, /g')
    [ "$n" -gt 4 ] && shown="$shown and $((n - 4)) more"
    printf '| %s | killed | %d | %s |\n' "$m" "$(($(date +%s) - t0))" "$shown"
  fi
done
echo
total=$(($(date +%s) - start))
if [ ${#survivors[@]} -eq 0 ]; then
  echo "mutants: ${#selected[@]} run, ${#selected[@]} killed, 0 survived (${total} s)"
  exit 0
fi
echo "mutants: ${#selected[@]} run, $((${#selected[@]} - ${#survivors[@]})) killed, ${#survivors[@]} survived: ${survivors[*]} (${total} s)"
exit 1
